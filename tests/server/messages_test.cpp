// protocol/messages: the control-message parser and the stream encoders (docs/protocol.md).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "protocol/messages/binary_header.hpp"
#include "protocol/messages/client_message.hpp"
#include "protocol/messages/coils_encoder.hpp"
#include "protocol/messages/mesh_encoder.hpp"
#include "protocol/messages/server_messages.hpp"

using namespace emalive::protocol;

namespace {

ParseError errorOf(const std::string& text) {
  ParseResult r = parseClientMessage(text);
  EXPECT_FALSE(r.message.has_value()) << text;
  return r.error;
}

CoilFrame sampleFrame() {
  CoilFrame f;
  f.times = {1234, 6.17, 1765640000.1, 1765640000.1003, 0.0};
  f.sensors.resize(3);
  f.sensors[0] = {{1.5f, -2.25f, 30.0f}, {0.0f, 0.6f, 0.8f}, 4.2f, CoilStatus::Ok};
  f.sensors[1] = {{9.0f, 9.0f, 9.0f}, {1.0f, 0.0f, 0.0f}, 300.0f, CoilStatus::Failed};
  f.sensors[2] = {{-1.0f, 0.5f, 2.0f}, {0.0f, 0.0f, 1.0f}, 7.5f, CoilStatus::Recovered};
  return f;
}

}  // namespace

TEST(ClientMessage, ParsesSubscribeWithAllFields) {
  ParseResult r = parseClientMessage(
      R"({"type":"subscribe","streams":["coils","bvh","mesh","status"],"format":"json","rate":60,"mesh_encoding":"int16"})");
  ASSERT_TRUE(r.message);
  const auto& s = std::get<SubscribeRequest>(*r.message);
  EXPECT_TRUE(s.coils && s.bvh && s.mesh && s.status);
  EXPECT_EQ(s.format, StreamFormat::Json);
  ASSERT_TRUE(s.rate_hz);
  EXPECT_DOUBLE_EQ(*s.rate_hz, 60.0);
  EXPECT_EQ(s.mesh_encoding, MeshEncoding::Int16);
}

TEST(ClientMessage, SubscribeDefaultsToBinaryAtDeviceRate) {
  ParseResult r = parseClientMessage(R"({"type":"subscribe","streams":["coils"]})");
  ASSERT_TRUE(r.message);
  const auto& s = std::get<SubscribeRequest>(*r.message);
  EXPECT_TRUE(s.coils);
  EXPECT_FALSE(s.bvh || s.mesh || s.status);
  EXPECT_EQ(s.format, StreamFormat::Binary);
  EXPECT_FALSE(s.rate_hz);
}

TEST(ClientMessage, RejectsMalformedInputWithCodes) {
  EXPECT_EQ(errorOf("not json").code, ErrorCode::BadJson);
  EXPECT_EQ(errorOf("").code, ErrorCode::BadJson);
  EXPECT_EQ(errorOf("[1,2]").code, ErrorCode::BadMessage);
  EXPECT_EQ(errorOf(R"({"streams":[]})").code, ErrorCode::BadMessage);
  EXPECT_EQ(errorOf(R"({"type":"dance"})").code, ErrorCode::UnknownType);
  const ParseError e = errorOf(R"({"type":"subscribe","streams":"coils"})");
  EXPECT_EQ(e.code, ErrorCode::BadMessage);
  EXPECT_NE(e.message.find("'streams'"), std::string::npos) << e.message;
  EXPECT_EQ(errorOf(R"({"type":"subscribe","streams":["video"]})").code, ErrorCode::BadMessage);
  EXPECT_EQ(errorOf(R"({"type":"subscribe","streams":[],"rate":0})").code, ErrorCode::BadMessage);
  EXPECT_EQ(errorOf(R"({"type":"subscribe","streams":[],"rate":-5})").code, ErrorCode::BadMessage);
  EXPECT_EQ(errorOf(R"({"type":"subscribe","streams":[],"format":"xml"})").code, ErrorCode::BadMessage);
}

// The probe's "rate":1e-300 was accepted and overflowed the decimation (issue 14).
TEST(ClientMessage, SubscribeRateHasADocumentedRange) {
  for (const char* bad : {"1e-300", "0.09", "10000.5", "1e308"}) {
    const ParseError e = errorOf(std::string(R"({"type":"subscribe","streams":["coils"],"rate":)") + bad + "}");
    EXPECT_EQ(e.code, ErrorCode::BadMessage) << bad;
    EXPECT_NE(e.message.find("between 0.1 and 10000 Hz"), std::string::npos) << e.message;
  }
  for (double ok : {0.1, 1.0, 10000.0}) {
    ParseResult r = parseClientMessage(R"({"type":"subscribe","streams":["coils"],"rate":)" + std::to_string(ok) + "}");
    ASSERT_TRUE(r.message) << ok << ": " << r.error.message;
    EXPECT_DOUBLE_EQ(*std::get<SubscribeRequest>(*r.message).rate_hz, ok);
  }
}

TEST(ClientMessage, ValidatesCommandArgumentsAndKeepsTheId) {
  ParseResult ok = parseClientMessage(
      R"({"type":"command","id":"c17","name":"seek","args":{"position_s":12.5},"token":"secret"})");
  ASSERT_TRUE(ok.message);
  const auto& c = std::get<CommandRequest>(*ok.message);
  EXPECT_EQ(c.id, "c17");
  EXPECT_EQ(c.name, CommandName::Seek);
  EXPECT_DOUBLE_EQ(c.position_s, 12.5);
  EXPECT_EQ(c.token, "secret");

  const ParseError missing = errorOf(R"({"type":"command","id":"c18","name":"seek","args":{}})");
  EXPECT_EQ(missing.code, ErrorCode::BadMessage);
  EXPECT_EQ(missing.id, "c18");
  EXPECT_EQ(errorOf(R"({"type":"command","id":"c19","name":"speed","args":{"factor":-1}})").id, "c19");
  EXPECT_EQ(errorOf(R"({"type":"command","id":"x","name":"selfdestruct"})").code, ErrorCode::UnknownType);
  EXPECT_EQ(errorOf(R"({"type":"command","name":"pause"})").code, ErrorCode::BadMessage);
  EXPECT_EQ(errorOf(R"({"type":"command","id":")" + std::string(65, 'a') + R"(","name":"pause"})").code,
            ErrorCode::BadMessage);
  EXPECT_EQ(errorOf(R"({"type":"command","id":"a","name":"capture_bind_pose","args":{"samples":0}})").code,
            ErrorCode::BadMessage);
}

TEST(CoilsJson, CarriesEveryFieldAndNullsForFailedSensors) {
  CoilFrame f = sampleFrame();
  CoilsJson msg = encodeCoilsJson(f, {"T1", "T2", "T3"});
  patchCoilsJsonTimeSent(msg, 1765640000.25);
  const auto j = nlohmann::json::parse(msg.text);
  EXPECT_EQ(j["type"], "coils");
  EXPECT_EQ(j["seq"], 1234);
  EXPECT_DOUBLE_EQ(j["t_device"].get<double>(), 6.17);
  EXPECT_NEAR(j["t_sent"].get<double>(), 1765640000.25, 1e-6);
  ASSERT_EQ(j["sensors"].size(), 3u);
  EXPECT_EQ(j["sensors"][0]["name"], "T1");
  EXPECT_FLOAT_EQ(j["sensors"][0]["pos"][1].get<float>(), -2.25f);
  EXPECT_FLOAT_EQ(j["sensors"][0]["axis"][2].get<float>(), 0.8f);
  EXPECT_EQ(j["sensors"][0]["status"], "ok");
  EXPECT_TRUE(j["sensors"][1]["pos"].is_null());
  EXPECT_EQ(j["sensors"][1]["status"], "failed");
  EXPECT_EQ(j["sensors"][2]["status"], "recovered");
}

TEST(CoilsJson, PatchingTimeSentKeepsTheLength) {
  CoilsJson msg = encodeCoilsJson(sampleFrame(), {});
  const std::size_t n = msg.text.size();
  patchCoilsJsonTimeSent(msg, 1.5);
  EXPECT_EQ(msg.text.size(), n);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(msg.text)["t_sent"].get<double>(), 1.5);
}

TEST(CoilsBinary, RoundTripsWithTheDocumentedLayout) {
  CoilFrame f = sampleFrame();
  std::string bin = encodeCoilsBinary(f);
  EXPECT_EQ(bin.size(), 48u + 4u + 32u * 3u);
  EXPECT_EQ(static_cast<unsigned char>(bin[0]), 1);  // kind coils
  EXPECT_EQ(static_cast<unsigned char>(bin[1]), 1);  // version
  patchBinaryTimeSent(bin, 42.0);
  auto back = decodeCoilsBinary(bin);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->times.seq, 1234u);
  EXPECT_DOUBLE_EQ(back->times.t_sent_s, 42.0);
  EXPECT_DOUBLE_EQ(back->times.t_processed_s, f.times.t_processed_s);
  ASSERT_EQ(back->sensors.size(), 3u);
  EXPECT_EQ(back->sensors[0].pos_mm, f.sensors[0].pos_mm);
  EXPECT_TRUE(std::isnan(back->sensors[1].pos_mm[0]));  // failed: NaN on the wire
  EXPECT_EQ(back->sensors[2].status, CoilStatus::Recovered);
  EXPECT_FLOAT_EQ(back->sensors[1].rms, 300.0f);
  EXPECT_FALSE(decodeCoilsBinary(bin.substr(0, bin.size() - 1)));
  bin[48 + 4 + 28] = 9;  // bad status byte
  EXPECT_FALSE(decodeCoilsBinary(bin));
}

TEST(MeshEncoder, Int16DeltasReconstructWithinOneQuantisationStep) {
  MeshEncoder enc(MeshEncoding::Int16, 30);
  MeshDecoder dec;
  MeshFrame m;
  const int v = 200;
  m.tongue_xyz.resize(v * 3);
  int keyframes = 0, deltas = 0;
  for (int k = 0; k < 70; ++k) {
    for (int i = 0; i < v * 3; ++i) m.tongue_xyz[i] = float(10.0 * std::sin(0.1 * i + 0.05 * k) + (i % 3));
    m.jaw_T[3] = float(k);
    FrameTimes t{std::uint64_t(k), k / 200.0, 0, 0, 0};
    const std::string msg = enc.encode(t, m, k == 50);
    auto d = dec.decode(msg);
    ASSERT_TRUE(d) << "message " << k;
    keyframes += (d->flags & kMeshFlagKeyframe) ? 1 : 0;
    deltas += (d->flags & kMeshFlagDelta) ? 1 : 0;
    if (k == 50) {
      EXPECT_TRUE(d->flags & kMeshFlagKeyframe);
    }
    EXPECT_FLOAT_EQ(d->jaw_T[3], float(k));
    for (int i = 0; i < v * 3; ++i) {
      const float step = (d->bounds[3 + i % 3] - d->bounds[i % 3]) / 65534.0f;
      ASSERT_NEAR(d->tongue_xyz[i], m.tongue_xyz[i], 0.51f * step + 1e-5f) << "message " << k << " value " << i;
    }
  }
  EXPECT_GE(keyframes, 3);  // first, every 30, forced
  EXPECT_GT(deltas, 50);
}

TEST(MeshEncoder, Float32IsAlwaysAKeyframeAndExact) {
  MeshEncoder enc(MeshEncoding::Float32);
  MeshFrame m;
  m.tongue_xyz = {1.0f, 2.0f, 3.0f, -4.5f, 5.25f, 6.0f};
  const std::string msg = enc.encode({7, 0, 0, 0, 0}, m);
  EXPECT_EQ(msg.size(), 48u + 80u + 6u * 4u);
  MeshDecoder dec;
  auto d = dec.decode(msg);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->flags, kMeshFlagKeyframe);
  EXPECT_EQ(d->tongue_xyz, m.tongue_xyz);
}

TEST(MeshDecoder, RejectsADeltaWithoutKeyframe) {
  MeshEncoder enc(MeshEncoding::Int16);
  MeshFrame m;
  m.tongue_xyz = {1, 2, 3};
  enc.encode({0, 0, 0, 0, 0}, m);
  const std::string delta = enc.encode({1, 0, 0, 0, 0}, m);
  MeshDecoder fresh;
  EXPECT_FALSE(fresh.decode(delta));
}

TEST(ServerMessages, HelloHasTheDocumentedKeys) {
  SessionInfo s;
  s.server = "emalive test";
  s.rate_hz = 200;
  s.sensors = {{"T1", "tongue_tip", 1}};
  const auto j = makeHello(s);
  EXPECT_EQ(j["type"], "hello");
  EXPECT_EQ(j["protocol"], kProtocolVersion);
  EXPECT_EQ(j["rate"], 200.0);
  EXPECT_TRUE(j["rig"].is_null());
  EXPECT_EQ(j["sensors"][0]["name"], "T1");
  const auto err = nlohmann::json::parse(makeError(ErrorCode::RateLimited, "slow down"));
  EXPECT_EQ(err["code"], "rate_limited");
}

TEST(MeshEncoder, Int16KeyframeWithANanVertexKeepsEveryOtherVertex) {
  // A NaN vertex goes out as the box minimum; the finite vertices after it must not be lost.
  MeshEncoder enc(MeshEncoding::Int16, 30);
  MeshDecoder dec;
  MeshFrame m;
  m.tongue_xyz = {1.0f, 2.0f, 3.0f, std::nanf(""), 0.0f, 0.0f, -4.0f, 5.5f, 6.25f, 7.0f, -8.0f, 9.0f};
  auto d = dec.decode(enc.encode(FrameTimes{1, 0.005, 0, 0, 0}, m, false));
  ASSERT_TRUE(d);
  ASSERT_TRUE(d->flags & kMeshFlagKeyframe);
  for (int i : {0, 1, 2, 6, 7, 8, 9, 10, 11}) {
    const float step = (d->bounds[3 + i % 3] - d->bounds[i % 3]) / 65534.0f;
    EXPECT_NEAR(d->tongue_xyz[i], m.tongue_xyz[i], 0.51f * step) << "value " << i;
  }
  EXPECT_FLOAT_EQ(d->tongue_xyz[3], d->bounds[0]);
}

TEST(ClientMessage, SubscribeAcceptsThePalateStream) {
  ParseResult r = parseClientMessage(R"({"type":"subscribe","streams":["palate"]})");
  ASSERT_TRUE(r.message);
  const auto& s = std::get<SubscribeRequest>(*r.message);
  EXPECT_TRUE(s.palate);
  EXPECT_FALSE(s.coils || s.bvh || s.mesh || s.status);
}

TEST(ServerMessages, PalateMessageAndHelloOfferIt) {
  PalateMessageInfo p;
  p.points_mm = {{-8.123456, 0.0, -5.5}, {-9.0, 0.0, -5.0}, {-20.0, 0.0, -4.0}};
  p.segment_starts = {0, 2};
  p.samples = 2400;
  p.coverage = 0.75;
  p.x_min_mm = -20.0;
  p.x_max_mm = -8.123456;
  const auto j = nlohmann::json::parse(makePalateMessage(p));
  EXPECT_EQ(j["type"], "palate");
  EXPECT_EQ(j["source"], "live");
  ASSERT_EQ(j["points_mm"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["points_mm"][0][0].get<double>(), -8.12);  // rounded to 0.01 mm
  EXPECT_EQ(j["segment_starts"], nlohmann::json({0, 2}));
  EXPECT_EQ(j["samples"], 2400);
  EXPECT_DOUBLE_EQ(j["x_range_mm"][1].get<double>(), -8.123456);

  SessionInfo s;
  EXPECT_EQ(makeHello(s)["streams"], nlohmann::json({"coils", "bvh", "status"}));
  s.live_palate = true;
  EXPECT_EQ(makeHello(s)["streams"].back(), "palate");
}
