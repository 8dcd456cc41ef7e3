#include "tests/protocol/stream_fixtures/fixture_writer.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace emalive::fixtures {

FixtureWriter::FixtureWriter(std::string dir) : dir_(std::move(dir)) {
  std::filesystem::create_directories(dir_);
}

std::string FixtureWriter::file(const std::string& name, const std::string& bytes) {
  const std::string path = dir_ + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
  return name;
}

void FixtureWriter::addCase(nlohmann::json c) { cases_.push_back(std::move(c)); }

std::size_t FixtureWriter::finish() {
  nlohmann::json manifest = {
      {"format", "emalive-stream-fixtures/1"},
      {"generator", "tests/protocol/stream_fixtures/make_stream_fixtures (protocol/messages and "
                    "protocol/formats encoders)"},
      {"cases", cases_}};
  file("manifest.json", manifest.dump(1) + "\n");
  return cases_.size();
}

nlohmann::json timesJson(const protocol::FrameTimes& t) {
  return {{"seq", t.seq},           {"seq_text", std::to_string(t.seq)},
          {"t_device", t.t_device_s}, {"t_received", t.t_received_s},
          {"t_processed", t.t_processed_s}, {"t_sent", t.t_sent_s}};
}

nlohmann::json numberOrNull(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("fixture self-check failed: " + what);
}

}  // namespace emalive::fixtures
