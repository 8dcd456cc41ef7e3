// Fuzz target of the cs5 codec (protocol/device/cs5_*): arbitrary bytes
//   - as a `data` reply: decoding succeeds exactly for the four sizes (else FormatError), and
//     then re-encoding gives the same bytes back, and the frame conversion keeps its rules;
//     every prefix long enough for a layout is decoded in that layout and round-trips too;
//   - as a text stream (greeting, status lines, payloads) in arbitrary splits: never a crash, the
//     replies are well formed;
//   - as what a client reads, after a greeting or from the first byte, with polls and quiet
//     periods at arbitrary points: every reply has its layout's size and decodes.
// Never a crash; any broken invariant aborts.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "protocol/device/cs5_client_stream.hpp"
#include "protocol/device/cs5_snapshot.hpp"
#include "protocol/device/cs5_text.hpp"
#include "protocol/format_error.hpp"

using namespace emalive::protocol;

namespace {

void checkRoundTrip(const std::uint8_t* data, std::size_t size, Cs5Layout layout) {
  Cs5Snapshot s;
  decodeCs5Snapshot(data, size, layout, s);
  const std::vector<std::uint8_t> again = encodeCs5Snapshot(s);
  if (again.size() != size || std::memcmp(again.data(), data, size) != 0) std::abort();
  for (Cs5Ag500Frames use : {Cs5Ag500Frames::Amplitudes, Cs5Ag500Frames::Poses}) {
    Frame f;
    f.seq = 5;
    cs5SnapshotToFrame(s, use, f);
    const Cs5LayoutInfo& l = s.info();
    if (f.seq != 5 || f.sensors != l.sensors || f.transmitters != l.transmitters) std::abort();
    if (f.kind == FrameKind::Amplitudes && (layout != Cs5Layout::Ag500 || use != Cs5Ag500Frames::Amplitudes)) std::abort();
    if ((f.valid_mask & ~lowBits(l.sensors)) != 0) std::abort();
    if (f.device.counter != s.counter || f.has_head_poses != l.head_block) std::abort();
  }
}

struct Splitter {
  explicit Splitter(std::uint32_t seed) : state(seed * 2654435761u + 1) {}
  std::uint32_t next() { return state = state * 1103515245u + 12345u; }
  std::size_t piece(std::size_t left) {
    const std::size_t n = 1 + (next() >> 16) % 700;
    return n < left ? n : left;
  }
  std::uint32_t state;
};

void runClientStream(const std::uint8_t* data, std::size_t size, bool greet_first) {
  Cs5ClientStream s;
  s.reset();
  if (greet_first) {
    const char* hello = "200 Welcome\r\n";
    if (s.feed(reinterpret_cast<const std::uint8_t*>(hello), std::strlen(hello)).kind !=
        Cs5ClientStream::Result::Kind::GreetingDone)
      std::abort();
    s.beginProbe();
  }
  Splitter split(size > 0 ? data[size - 1] : 0);
  std::size_t at = 0;
  int replies = 0;
  while (at < size && s.phase() != Cs5ClientStream::Phase::Failed) {
    const std::size_t n = split.piece(size - at);
    Cs5ClientStream::Result r = s.feed(data + at, n);
    at += n;
    const std::uint32_t dice = split.next() >> 24;
    if (r.kind == Cs5ClientStream::Result::Kind::NeedMore && dice < 64) r = s.quiet();
    if (r.kind == Cs5ClientStream::Result::Kind::GreetingDone) r = s.beginProbe();
    if (r.kind == Cs5ClientStream::Result::Kind::Reply) {
      if (!s.layout() || s.replySize() != cs5LayoutInfo(*s.layout()).reply_bytes) std::abort();
      Cs5Snapshot snap;
      decodeCs5Snapshot(s.reply(), s.replySize(), *s.layout(), snap);  // must not throw
      if (s.partial() != 0) std::abort();
      ++replies;
      s.beginPoll();
    }
    if (r.kind == Cs5ClientStream::Result::Kind::Error && s.phase() != Cs5ClientStream::Phase::Failed) std::abort();
    if (s.partial() > kCs5LargestReplyBytes) std::abort();
  }
  if (replies > 0 && !s.layout()) std::abort();
}

void runTextStream(const std::uint8_t* data, std::size_t size) {
  Cs5ReplyParser p;
  Splitter split(size > 0 ? data[0] : 0);
  for (int i = 0; i < 16; ++i) p.expectReply((split.next() >> 20) & 1u);
  std::vector<Cs5Reply> out;
  std::size_t at = 0;
  while (at < size) {
    const std::size_t n = split.piece(size - at);
    p.feed(data + at, n, out);
    at += n;
  }
  for (const Cs5Reply& r : out) {
    if (r.code != 0 && (r.code < 100 || r.code > 999)) std::abort();
    if (r.lines.empty()) std::abort();
    for (const auto& l : r.lines)
      if (l.size() > kCs5MaxLineBytes) std::abort();
    (void)cs5GreetingError(r);
    (void)cs5Printable(r.summary());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // As one whole reply.
  const std::optional<Cs5Layout> layout = cs5LayoutForSize(size);
  try {
    const Cs5Snapshot s = decodeCs5Snapshot(data, size);
    if (!layout || s.layout != *layout) std::abort();
    checkRoundTrip(data, size, *layout);
  } catch (const FormatError&) {
    if (layout) std::abort();
  }
  // Every layout that fits, on a prefix.
  for (int i = 0; i < kCs5Layouts; ++i) {
    const Cs5LayoutInfo& l = cs5LayoutAt(i);
    if (size >= l.reply_bytes) checkRoundTrip(data, l.reply_bytes, l.layout);
  }
  (void)isEmptyCs5Reply(data, size);
  runTextStream(data, size);
  runClientStream(data, size, true);
  runClientStream(data, size, false);
  return 0;
}
