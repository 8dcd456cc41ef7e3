// The cs5 client against scripted peers that misbehave in ways the fake device does not: a
// refused greeting, text where a binary reply belongs, a reply of no layout's size, a peer that
// stops in the middle of a reply. Never a hang, never a crash; the status names what came.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>

#include "drivers/cs5/cs5_source.hpp"
#include "protocol/device/cs5_snapshot.hpp"
#include "tests/drivers/cs5/cs5_test_support.hpp"
#include "tests/drivers/driver_test_support.hpp"

namespace emalive::drivers {
namespace {

using test::CollectingSink;
using test::RawSocket;
using test::ScriptedPeer;

bool reasonContains(CollectingSink& sink, const std::string& text) {
  return sink.waitFor([&](const auto&, const auto& st) {
    for (const auto& s : st)
      if (s.reason.find(text) != std::string::npos) return true;
    return false;
  });
}

std::string ag500Reply(std::uint32_t counter) {
  protocol::Cs5Snapshot s;
  s.counter = counter;
  s.data_s[0] = 1.0f;
  std::vector<std::uint8_t> b = protocol::encodeCs5Snapshot(s);
  return std::string(b.begin(), b.end());
}

// Connects the client to the peer and plays the greeting; returns the peer's end after the
// client's first `data`.
RawSocket greetAndTakeProbe(ScriptedPeer& peer) {
  RawSocket s = peer.accept();
  if (!s.valid()) return s;
  s.send("200 Welcome\n");
  std::optional<std::string> line = s.readLine();
  EXPECT_EQ(line, std::optional<std::string>("data"));
  return s;
}

TEST(Cs5SourcePeer, ARefusedGreetingIsNamedInTheStatus) {
  ScriptedPeer peer;
  Cs5Source client(test::cs5ClientOptions(peer.port()));
  CollectingSink sink;
  client.start(sink);
  RawSocket s = peer.accept();
  ASSERT_TRUE(s.valid());
  s.send("503 busy: another client is connected\n");
  EXPECT_TRUE(reasonContains(sink, "503 busy: another client is connected"));
  client.stop();
  EXPECT_EQ(client.counters().decode_errors, 0u) << "a refusal is not a reply we failed to decode";
  EXPECT_EQ(client.counters().frames, 0u);
}

TEST(Cs5SourcePeer, ATextAnswerToDataIsADecodeErrorNamingTheText) {
  ScriptedPeer peer;
  Cs5Source client(test::cs5ClientOptions(peer.port()));
  CollectingSink sink;
  client.start(sink);
  RawSocket s = greetAndTakeProbe(peer);
  ASSERT_TRUE(s.valid());
  s.send("500 unknown command 'data'\n");
  EXPECT_TRUE(reasonContains(sink, "answered 'data' with text: '500 unknown command 'data''"));
  client.stop();
  EXPECT_EQ(client.counters().decode_errors, 1u);
}

TEST(Cs5SourcePeer, AReplyOfNoLayoutsSizeIsADecodeErrorNamingTheSize) {
  ScriptedPeer peer;
  Cs5Source client(test::cs5ClientOptions(peer.port()));
  CollectingSink sink;
  client.start(sink);
  RawSocket s = greetAndTakeProbe(peer);
  ASSERT_TRUE(s.valid());
  s.send(std::string(1000, '\x05'));
  EXPECT_TRUE(reasonContains(sink, "reply to 'data' of 1000 bytes"));
  EXPECT_TRUE(reasonContains(sink, "960 (AG500)"));
  EXPECT_TRUE(s.closedByPeer()) << "the client drops the connection";
  client.stop();
  EXPECT_EQ(client.counters().decode_errors, 1u);
  EXPECT_EQ(client.counters().frames, 0u);
}

TEST(Cs5SourcePeer, APeerThatStopsMidReplyNeitherHangsTheClientNorStop) {
  ScriptedPeer peer;
  Cs5Options o = test::cs5ClientOptions(peer.port());
  o.net.silence_timeout_ms = 200;
  Cs5Source client(o);
  CollectingSink sink;
  client.start(sink);
  RawSocket s = greetAndTakeProbe(peer);
  ASSERT_TRUE(s.valid());
  s.send(ag500Reply(7));  // a whole probe reply (960 bytes: complete after the quiet period)
  ASSERT_TRUE(sink.waitForFrames(1));
  ASSERT_EQ(s.readLine(), std::optional<std::string>("data"));
  s.send(ag500Reply(8).substr(0, 500));  // ... and then nothing more, connection kept open
  // The silence watchdog is the reply timeout: the half reply is a counted decode error.
  EXPECT_TRUE(reasonContains(sink, "no data from 127.0.0.1:" + std::to_string(peer.port()) + " for 200 ms"));
  EXPECT_EQ(client.counters().decode_errors, 1u);
  EXPECT_EQ(client.counters().frames, 1u);

  // Again, and stop while the peer holds a half reply: stop() returns at once.
  RawSocket again = greetAndTakeProbe(peer);
  ASSERT_TRUE(again.valid());
  again.send(ag500Reply(9).substr(0, 300));
  ASSERT_TRUE(sink.waitFor([&](const auto&, const auto& st) {
    return !st.empty() && st.back().reason.find("asking for the reply layout") != std::string::npos;
  }));
  const auto t0 = std::chrono::steady_clock::now();
  client.stop();
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(stop_s, 1.0);
  EXPECT_EQ(client.status().state, SourceState::Disconnected);
  EXPECT_EQ(client.counters().decode_errors, 1u) << "stopping is not a decode error";
}

TEST(Cs5SourcePeer, StopReturnsPromptlyWhileConnectingToAPeerThatNeverGreets) {
  ScriptedPeer peer;
  Cs5Source client(test::cs5ClientOptions(peer.port()));
  CollectingSink sink;
  client.start(sink);
  RawSocket s = peer.accept();
  ASSERT_TRUE(s.valid());
  const auto t0 = std::chrono::steady_clock::now();
  client.stop();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_TRUE(s.closedByPeer());
}

}  // namespace
}  // namespace emalive::drivers
