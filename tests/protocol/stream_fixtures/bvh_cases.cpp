// BVH fixtures from protocol/formats (bvhHeaderText, bvhMotionLine), built the way the daemon
// builds the bvh stream (server/daemon/daemon.cpp: one multi-ROOT header at 1 / the client's
// rate with Frames: 0, then each frame's motion line without its newline): one ROOT per sensor,
// a failed sensor (NaN record -> "nan"), axes straight up (antiparallel to the End Site: the
// half-turn branch) and straight down; and the single-root variant as a whole file.
#include <cmath>
#include <limits>
#include <vector>

#include "protocol/formats/bvh.hpp"
#include "tests/protocol/stream_fixtures/fixture_writer.hpp"

namespace emalive::fixtures {
namespace {

using nlohmann::json;
using protocol::PosRecord;

// Positions travel as the float32's shortest decimal ("%.6g" .. "%.9g"); the reader's double
// of that text is within half a float32 ulp of the float: 3.9e-6 mm below 128 mm.
constexpr double kHalfUlpMm = 3.9e-6;

const std::vector<std::string> kNames = {"T1", "T2", "T3", "JAW", "UL", "LL",
                                         "T4", "REF_L", "REF_R", "NOSE", "UI", "SPARE"};

std::vector<PosRecord> frameAt(int k) {
  std::vector<PosRecord> r;
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    const double di = double(i);
    r.push_back({float(-50.0 + 5.3 * di + 0.5 * k), float(di - 6.0 + 0.25 * k), float(-10.0 + 2.1 * di - 0.75 * k),
                 float(-170.0 + 31.0 * di + 7.0 * k), float(-75.0 + 13.0 * di - 3.0 * k), float(1.0 + 0.1 * di), 0.0f});
  }
  r[2].theta_deg = 90.0f;   // axis (0, 0, 1): antiparallel to the End Site (0, 0, -1)
  r[3].theta_deg = -90.0f;  // axis (0, 0, -1): the identity rotation
  if (k == 1) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    r[6] = {nan, nan, nan, nan, nan, nan, nan};  // a failed sensor in this frame
  }
  return r;
}

json expectedFrame(const std::vector<PosRecord>& records) {
  json sensors = json::array();
  for (std::size_t i = 0; i < records.size(); ++i) {
    const PosRecord& r = records[i];
    json s = {{"name", kNames[i]}};
    if (std::isfinite(r.x_mm)) {
      const auto a = protocol::axisFromAngles(r.phi_deg, r.theta_deg);
      s["pos"] = {double(r.x_mm), double(r.y_mm), double(r.z_mm)};
      s["axis"] = {a[0], a[1], a[2]};
    } else {
      s["pos"] = nullptr;
      s["axis"] = nullptr;
    }
    sensors.push_back(s);
  }
  return {{"sensors", sensors}};
}

std::string lineWithoutNewline(const protocol::BvhLayout& layout, const std::vector<PosRecord>& r) {
  std::string line = protocol::bvhMotionLine(layout, r.data());
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line;
}

}  // namespace

void addBvhCases(FixtureWriter& w) {
  constexpr int kFrames = 4;
  json expected = json::array();
  std::vector<std::vector<PosRecord>> frames;
  for (int k = 0; k < kFrames; ++k) {
    frames.push_back(frameAt(k));
    expected.push_back(expectedFrame(frames.back()));
  }
  {
    protocol::BvhLayout layout;
    layout.names = kNames;
    layout.rate_hz = 200.0 / 3.0;  // a client subscribed at 60/s of a 200 Hz source (k = 3)
    const std::string header = protocol::bvhHeaderText(layout, 0);
    std::string lines;
    for (const auto& f : frames) lines += lineWithoutNewline(layout, f) + "\n";
    require(lines.find("nan") != std::string::npos, "the failed sensor is written as nan");
    w.addCase({{"name", "bvh_stream"}, {"type", "bvh"},
               {"files", {w.file("bvh_stream_header.txt", header), w.file("bvh_stream_lines.txt", lines)}},
               {"frame_time", 1.0 / layout.rate_hz}, {"roots", kNames.size()},
               {"tolerance_mm", kHalfUlpMm}, {"tolerance_axis", 2e-6}, {"expected", expected}});
  }
  {
    protocol::BvhLayout layout;
    layout.names = kNames;
    layout.rate_hz = 200.0;
    layout.single_root = true;
    std::string text = protocol::bvhHeaderText(layout, kFrames);
    for (const auto& f : frames) text += protocol::bvhMotionLine(layout, f.data());
    w.addCase({{"name", "bvh_file_single_root"}, {"type", "bvh_file"},
               {"files", {w.file("bvh_single_root.bvh", text)}}, {"frame_time", 1.0 / layout.rate_hz},
               {"roots", 1}, {"tolerance_mm", kHalfUlpMm}, {"tolerance_axis", 2e-6}, {"expected", expected}});
  }
}

}  // namespace emalive::fixtures
