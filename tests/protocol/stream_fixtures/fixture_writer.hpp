#pragma once
// Writes the stream fixtures the browser viewer's unit tests decode (web-client/test/
// stream_fixtures.test.js): message files produced by the server-side encoders of
// protocol/messages and protocol/formats, and manifest.json (format "emalive-stream-fixtures/1")
// with one case per message sequence and the values the C++ side decoded or put in.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "protocol/messages/frame_messages.hpp"

namespace emalive::fixtures {

class FixtureWriter {
 public:
  explicit FixtureWriter(std::string dir);

  // Writes bytes to dir/name (binary, exactly as the hub sends them) and returns name.
  std::string file(const std::string& name, const std::string& bytes);
  // Appends a case {name, type, files, expected, ...}.
  void addCase(nlohmann::json c);
  // Writes manifest.json; returns the number of cases.
  std::size_t finish();

 private:
  std::string dir_;
  nlohmann::json cases_ = nlohmann::json::array();
};

// {seq, seq_text, t_device, t_received, t_processed, t_sent}: seq_text keeps a u64 exact.
nlohmann::json timesJson(const protocol::FrameTimes& t);
// A finite float as a JSON number, else null (JSON has no NaN).
nlohmann::json numberOrNull(double v);
// Throws std::runtime_error(what) unless ok: the program checks its own fixtures.
void require(bool ok, const std::string& what);

void addCoilsCases(FixtureWriter& w);
void addMeshCases(FixtureWriter& w);
void addBvhCases(FixtureWriter& w);
void addServerMessageCases(FixtureWriter& w);

}  // namespace emalive::fixtures
