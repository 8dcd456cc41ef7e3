// Coils fixtures: binary kind 1 (as the hub sends it, t_sent patched per client) and the JSON
// format, for frames with every status, NaN poses of failed/missing sensors, a NaN rms, an empty
// frame and sequence numbers at the u32 boundary and at 2^53 − 1 (the largest a JS Number holds
// exactly).
#include <cmath>
#include <limits>
#include <vector>

#include "protocol/messages/binary_header.hpp"
#include "protocol/messages/coils_encoder.hpp"
#include "tests/protocol/stream_fixtures/fixture_writer.hpp"

namespace emalive::fixtures {
namespace {

using protocol::CoilFrame;
using protocol::CoilStatus;
using nlohmann::json;

const std::vector<std::string> kNames = {"T1", "T2", "T3", "JAW", "UL", "LL",
                                         "T4", "REF_L", "REF_R", "NOSE", "UI", "SPARE"};

protocol::FrameTimes timesFor(std::uint64_t seq) {
  protocol::FrameTimes t;
  t.seq = seq;
  t.t_device_s = double(seq % 1000000) * 0.005;
  t.t_received_s = 1765640000.0 + double(seq % 1000) * 0.005;
  t.t_processed_s = t.t_received_s + 0.00021;
  t.t_sent_s = 0.0;  // stamped per client below, as the hub does
  return t;
}

CoilFrame makeFrame(std::uint64_t seq, std::size_t n) {
  CoilFrame f;
  f.times = timesFor(seq);
  for (std::size_t i = 0; i < n; ++i) {
    protocol::CoilPose p;
    const double a = 0.7 * double(i);
    const double ax[3] = {std::sin(a), 0.6 * std::cos(a), 0.3 + 0.01 * double(i)};
    const double len = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    p.pos_mm = {float(-50.0 + 5.3 * double(i)), float(double(i % 3) - 1.1), float(-10.0 + 2.17 * double(i))};
    p.axis = {float(ax[0] / len), float(ax[1] / len), float(ax[2] / len)};
    p.rms = float(1.5 + 0.37 * double(i));
    p.status = CoilStatus::Ok;
    f.sensors.push_back(p);
  }
  return f;
}

// What a decoder must produce: pos/axis null (NaN) unless ok/recovered.
json expectedFrame(const CoilFrame& f) {
  json e = timesJson(f.times);
  json sensors = json::array();
  for (std::size_t i = 0; i < f.sensors.size(); ++i) {
    const auto& s = f.sensors[i];
    const bool pose = s.status == CoilStatus::Ok || s.status == CoilStatus::Recovered;
    json vec3 = json::array(), axis = json::array();
    for (int k = 0; k < 3; ++k) {
      vec3.push_back(double(s.pos_mm[k]));
      axis.push_back(double(s.axis[k]));
    }
    sensors.push_back({{"name", i < kNames.size() ? kNames[i] : "S" + std::to_string(i + 1)},
                       {"pos", pose ? vec3 : json(nullptr)},
                       {"axis", pose ? axis : json(nullptr)},
                       {"rms", numberOrNull(s.rms)},
                       {"status", protocol::toString(s.status)}});
  }
  e["sensors"] = sensors;
  return e;
}

void addBinary(FixtureWriter& w, const std::string& name, CoilFrame f, double t_sent_s) {
  std::string bytes = protocol::encodeCoilsBinary(f);
  protocol::patchBinaryTimeSent(bytes, t_sent_s);
  f.times.t_sent_s = t_sent_s;
  const auto back = protocol::decodeCoilsBinary(bytes);
  require(back && back->times.seq == f.times.seq && back->sensors.size() == f.sensors.size(),
          name + ": the C++ decoder reads the frame back");
  w.addCase({{"name", name}, {"type", "coils"}, {"files", {w.file(name + ".bin", bytes)}},
             {"bytes", bytes.size()}, {"expected", {expectedFrame(f)}}});
}

}  // namespace

void addCoilsCases(FixtureWriter& w) {
  CoilFrame f = makeFrame(1234, 12);
  f.sensors[4].status = CoilStatus::Recovered;
  f.sensors[6].status = CoilStatus::Failed;   // its pos/axis values must not reach the wire
  f.sensors[11].status = CoilStatus::Missing;
  f.sensors[11].rms = std::numeric_limits<float>::quiet_NaN();
  f.sensors[9].rms = 0.0f;
  addBinary(w, "coils_12", f, 1765640000.0071);
  require(protocol::encodeCoilsBinary(f).size() == 436, "12 sensors give 436 bytes (protocol.md)");

  for (std::uint64_t seq : {std::uint64_t(0xFFFFFFFFu), std::uint64_t(0x100000000u),
                            std::uint64_t(9007199254740991u)})
    addBinary(w, "coils_seq_" + std::to_string(seq), makeFrame(seq, 4), 1765640001.5);
  addBinary(w, "coils_empty", makeFrame(7, 0), 1765640002.25);

  // JSON format: the expected values are what a JSON parser reads from the text (t_sent is
  // written at a fixed width with 6 decimals).
  protocol::CoilsJson text = protocol::encodeCoilsJson(f, kNames);
  protocol::patchCoilsJsonTimeSent(text, 1765640000.0071);
  const json parsed = json::parse(text.text);
  json e = expectedFrame(f);
  e["t_sent"] = parsed.at("t_sent");
  for (std::size_t i = 0; i < f.sensors.size(); ++i) {
    const json& s = parsed.at("sensors").at(i);
    e["sensors"][i]["pos"] = s.at("pos");
    e["sensors"][i]["axis"] = s.at("axis");
    e["sensors"][i]["rms"] = s.at("rms");
  }
  w.addCase({{"name", "coils_12_json"}, {"type", "coils_json"},
             {"files", {w.file("coils_12.json", text.text)}}, {"expected", {e}}});
}

}  // namespace emalive::fixtures
