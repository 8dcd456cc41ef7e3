// The text side of cs5 (greeting, status lines, payloads) and the client's byte-stream state
// machine (greeting, layout probe, fixed-size replies), fed in arbitrary splits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "protocol/device/cs5_client_stream.hpp"
#include "protocol/device/cs5_snapshot.hpp"
#include "protocol/device/cs5_text.hpp"

namespace emalive::protocol {
namespace {

using ::testing::HasSubstr;
using Kind = Cs5ClientStream::Result::Kind;

std::vector<Cs5Reply> parseInPieces(const std::string& text, const std::vector<bool>& expect, std::size_t piece) {
  Cs5ReplyParser p;
  for (bool e : expect) p.expectReply(e);
  std::vector<Cs5Reply> out;
  for (std::size_t at = 0; at < text.size(); at += piece)
    p.feed(reinterpret_cast<const std::uint8_t*>(text.data() + at), std::min(piece, text.size() - at), out);
  return out;
}

Cs5ClientStream::Result feed(Cs5ClientStream& s, const std::string& bytes) {
  return s.feed(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

std::string reply(Cs5Layout layout, std::uint32_t counter) {
  Cs5Snapshot snap;
  snap.layout = layout;
  snap.counter = counter;
  std::vector<std::uint8_t> b = encodeCs5Snapshot(snap);
  return std::string(b.begin(), b.end());
}

TEST(Cs5Text, ParsesStatusLinesOfTheGrammar) {
  auto a = parseCs5StatusLine("200 Welcome");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->code, 200);
  EXPECT_FALSE(a->more);
  EXPECT_EQ(a->text, "Welcome");
  auto b = parseCs5StatusLine("200-rsPreparing");
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->more);
  EXPECT_EQ(b->text, "rsPreparing");
  EXPECT_TRUE(parseCs5StatusLine("404"));
  EXPECT_FALSE(parseCs5StatusLine("20 x"));
  EXPECT_FALSE(parseCs5StatusLine("2000 x"));
  EXPECT_FALSE(parseCs5StatusLine("abc def"));
  EXPECT_FALSE(parseCs5StatusLine("099 low"));
}

TEST(Cs5Text, AssemblesMultiLineRepliesAndPayloadsInAnySplit) {
  const std::string text =
      "200 Welcome\r\n"
      "200-rsPreparing\n200 rsPrepared\n.\n"
      "200 Ok\nsweep 3\nsecond line\n.\n"
      "\n"
      "500 unknown command 'x'\n";
  for (std::size_t piece : {1u, 2u, 3u, 7u, 1000u}) {
    const std::vector<Cs5Reply> r = parseInPieces(text, {false, true, true, false}, piece);
    ASSERT_EQ(r.size(), 4u) << "piece " << piece;
    EXPECT_EQ(r[0].code, 200);
    EXPECT_EQ(r[0].text, "Welcome");  // CR dropped
    EXPECT_EQ(r[1].code, 200);
    EXPECT_EQ(r[1].text, "rsPrepared");
    EXPECT_EQ(r[1].lines.size(), 2u);
    EXPECT_TRUE(r[1].payload.empty());
    EXPECT_EQ(r[1].summary(), "200-rsPreparing / 200 rsPrepared");
    EXPECT_THAT(r[2].payload, ::testing::ElementsAre("sweep 3", "second line"));
    EXPECT_EQ(r[3].code, 500);
    EXPECT_FALSE(r[3].ok());
  }
}

TEST(Cs5Text, ALineOutsideTheGrammarEndsTheReplyAsItIs) {
  const std::vector<Cs5Reply> r = parseInPieces("hello there\n200 Ok\n", {}, 5);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].code, 0);
  EXPECT_EQ(r[0].text, "hello there");
  EXPECT_EQ(r[1].code, 200);
}

TEST(Cs5Text, AnOverlongLineIsFlagged) {
  Cs5ReplyParser p;
  std::vector<Cs5Reply> out;
  const std::string junk(kCs5MaxLineBytes + 10, 'x');
  p.feed(reinterpret_cast<const std::uint8_t*>(junk.data()), junk.size(), out);
  EXPECT_TRUE(p.overlong());
  EXPECT_TRUE(out.empty());
}

TEST(Cs5Text, AGreetingMustBe2xxAndTheErrorNamesIt) {
  Cs5Reply ok;
  ok.code = 200;
  ok.lines = {"200 Welcome"};
  EXPECT_EQ(cs5GreetingError(ok), "");
  Cs5Reply odd;  // not a status line at all: tolerated
  odd.lines = {"cs5recorder ready"};
  EXPECT_EQ(cs5GreetingError(odd), "");
  Cs5Reply busy;
  busy.code = 503;
  busy.lines = {"503 busy: another client"};
  EXPECT_THAT(cs5GreetingError(busy), HasSubstr("503 busy: another client"));
  EXPECT_THAT(cs5GreetingError(busy), HasSubstr("not a 2xx"));
}

TEST(Cs5ClientStream, ProbesEachLayoutFromTheReplySize) {
  for (int i = 0; i < kCs5Layouts; ++i) {
    const Cs5LayoutInfo& l = cs5LayoutAt(i);
    Cs5ClientStream s;
    s.reset();
    auto g = feed(s, "200 Welcome\n");
    ASSERT_EQ(g.kind, Kind::GreetingDone);
    EXPECT_EQ(g.text, "200 Welcome");
    EXPECT_EQ(s.beginProbe().kind, Kind::NeedMore);
    const std::string r = reply(l.layout, 10);
    auto a = feed(s, r.substr(0, 500));
    EXPECT_EQ(a.kind, Kind::NeedMore);
    auto b = feed(s, r.substr(500));
    if (l.reply_bytes == kCs5LargestReplyBytes) {
      ASSERT_EQ(b.kind, Kind::Reply) << "3120 bytes is complete without waiting";
    } else {
      ASSERT_EQ(b.kind, Kind::NeedMore);
      EXPECT_TRUE(s.wantsQuietTimer());
      ASSERT_EQ(s.quiet().kind, Kind::Reply);
    }
    EXPECT_EQ(s.layout(), l.layout);
    EXPECT_EQ(s.replySize(), l.reply_bytes);
    // Later replies: exactly that size, in any split.
    s.beginPoll();
    const std::string r2 = reply(l.layout, 11);
    for (std::size_t at = 0; at + 1 < r2.size(); at += 100)
      ASSERT_EQ(feed(s, r2.substr(at, std::min<std::size_t>(100, r2.size() - 1 - at))).kind, Kind::NeedMore);
    EXPECT_EQ(s.partial(), r2.size() - 1);
    ASSERT_EQ(feed(s, r2.substr(r2.size() - 1)).kind, Kind::Reply);
    EXPECT_EQ(decodeCs5Snapshot(s.reply(), s.replySize()).counter, 11u);
    EXPECT_EQ(s.partial(), 0u);
  }
}

// A reconnection to the same device takes a reply of its known size at once (no quiet
// period, no samples lost to it); after an error the next connection probes again.
TEST(Cs5ClientStream, AReconnectTakesTheKnownLayoutsReplyWithoutTheQuietPeriod) {
  Cs5ClientStream s;
  s.reset();
  ASSERT_EQ(feed(s, "200 Welcome\n").kind, Kind::GreetingDone);
  s.beginProbe();
  ASSERT_EQ(feed(s, reply(Cs5Layout::Ag501x16, 1)).kind, Kind::NeedMore);
  ASSERT_EQ(s.quiet().kind, Kind::Reply);
  s.reset();  // the connection was lost; a new one to the same device
  ASSERT_EQ(feed(s, "200 Welcome\n").kind, Kind::GreetingDone);
  s.beginProbe();
  ASSERT_EQ(feed(s, reply(Cs5Layout::Ag501x16, 9)).kind, Kind::Reply);
  EXPECT_EQ(s.layout(), Cs5Layout::Ag501x16);
  // The device was reconfigured to 24 channels behind the next reconnect: its longer reply is an
  // error, and the connection after it probes with the quiet period again.
  s.reset();
  ASSERT_EQ(feed(s, "200 Welcome\n").kind, Kind::GreetingDone);
  s.beginProbe();
  const std::string big = reply(Cs5Layout::Ag501x12, 20);  // 1248 bytes, not the known 1648
  EXPECT_EQ(feed(s, big).kind, Kind::NeedMore);
  EXPECT_EQ(s.quiet().kind, Kind::Reply);
  EXPECT_EQ(s.layout(), Cs5Layout::Ag501x12);
  s.beginPoll();
  EXPECT_EQ(feed(s, reply(Cs5Layout::Ag501x12, 21) + "xx").kind, Kind::Error);
  s.reset();
  ASSERT_EQ(feed(s, "200 Welcome\n").kind, Kind::GreetingDone);
  s.beginProbe();
  EXPECT_EQ(feed(s, reply(Cs5Layout::Ag501x12, 22)).kind, Kind::NeedMore) << "no guess after an error";
}

TEST(Cs5ClientStream, TheProbeReplyMayFollowTheGreetingInOneRead) {
  Cs5ClientStream s;
  s.reset();
  auto g = feed(s, "200 Welcome\n" + reply(Cs5Layout::Ag501x24, 1));
  ASSERT_EQ(g.kind, Kind::GreetingDone);
  auto r = s.beginProbe();
  ASSERT_EQ(r.kind, Kind::Reply);
  EXPECT_EQ(s.layout(), Cs5Layout::Ag501x24);
}

TEST(Cs5ClientStream, AProbeReplyOfAnotherSizeIsAnErrorNamingTheSize) {
  Cs5ClientStream s;
  s.reset();
  feed(s, "200 Welcome\n");
  s.beginProbe();
  feed(s, std::string(1000, '\x01'));
  auto r = s.quiet();
  ASSERT_EQ(r.kind, Kind::Error);
  EXPECT_THAT(r.text, HasSubstr("1000 bytes"));
  EXPECT_THAT(r.text, HasSubstr("960"));
  EXPECT_THAT(r.text, HasSubstr("3120"));

  Cs5ClientStream big;
  big.reset();
  feed(big, "200 Welcome\n");
  big.beginProbe();
  auto b = feed(big, std::string(3200, '\x01'));
  ASSERT_EQ(b.kind, Kind::Error);
  EXPECT_THAT(b.text, HasSubstr("3200 bytes"));
}

TEST(Cs5ClientStream, ATextReplyToTheProbeIsNamed) {
  Cs5ClientStream s;
  s.reset();
  feed(s, "200 Welcome\n");
  s.beginProbe();
  EXPECT_EQ(feed(s, "500 unknown command 'data'\n").kind, Kind::NeedMore);
  auto r = s.quiet();
  ASSERT_EQ(r.kind, Kind::Error);
  EXPECT_THAT(r.text, HasSubstr("text: '500 unknown command 'data''"));
}

TEST(Cs5ClientStream, BytesBeyondAReplyAreAnError) {
  Cs5ClientStream s;
  s.reset();
  feed(s, "200 Welcome\n" + reply(Cs5Layout::Ag501x24, 1));
  ASSERT_EQ(s.beginProbe().kind, Kind::Reply);
  s.beginPoll();
  auto r = feed(s, reply(Cs5Layout::Ag501x24, 2) + "xx");
  ASSERT_EQ(r.kind, Kind::Error);
  EXPECT_THAT(r.text, HasSubstr("2 bytes beyond the 3120-byte reply"));

  Cs5ClientStream idle;
  idle.reset();
  feed(idle, "200 Welcome\n" + reply(Cs5Layout::Ag501x24, 1));
  ASSERT_EQ(idle.beginProbe().kind, Kind::Reply);
  auto late = feed(idle, "abc");  // before the next poll
  ASSERT_EQ(late.kind, Kind::Error);
  EXPECT_THAT(late.text, HasSubstr("3 unexpected bytes"));
}

TEST(Cs5ClientStream, ARefusedGreetingIsNamed) {
  Cs5ClientStream s;
  s.reset();
  auto r = feed(s, "200-hello\n421 too many clients\n");
  ASSERT_EQ(r.kind, Kind::GreetingRefused);
  EXPECT_THAT(r.text, HasSubstr("421 too many clients"));
}

TEST(Cs5ClientStream, AShortProbeWaitsForMoreUnlessItIsText) {
  Cs5ClientStream s;
  s.reset();
  feed(s, "200 Welcome\n");
  s.beginProbe();
  feed(s, std::string(500, '\0'));
  EXPECT_EQ(s.quiet().kind, Kind::NeedMore);  // the silence watchdog bounds this wait
  EXPECT_EQ(s.partial(), 500u);
}

}  // namespace
}  // namespace emalive::protocol
