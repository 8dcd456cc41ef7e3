#pragma once
// What a cs5recorder client reads, as a pure state machine over the bytes of one connection (the
// driver owns the socket, the timers and the sending; tests and the fuzzer drive this directly):
//
//   Greeting      the first reply, a text line (`200 Welcome`); 2xx or a non-status line: ok
//   Probing       the reply to the first `data`, whose size is not known yet: it is complete at
//                 3120 bytes (the largest layout) or when no byte came for a quiet period (the
//                 driver's timer calls quiet()) after at least 960 bytes; its size must then be
//                 one of the four, which fixes the layout for the connection. After a reconnect
//                 (reset() without an error) a reply of the previous layout's size is taken at
//                 once, without the quiet period
//   AwaitingReply after each later `data`: exactly the layout's size
//   Idle          between a reply and the next poll: no byte may come
//
// Errors are final for the connection (the driver drops it and reconnects): a non-2xx greeting
// (GreetingRefused), a probe reply of another size (text replies are named as such), bytes
// beyond a reply (Error). A
// connection that ends mid-reply (truncated) is the driver's to see: partial() says so.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "protocol/device/cs5_layout.hpp"
#include "protocol/device/cs5_text.hpp"

namespace emalive::protocol {

class Cs5ClientStream {
 public:
  enum class Phase { Greeting, GreetingDone, Probing, AwaitingReply, Idle, Failed };

  struct Result {
    enum class Kind {
      NeedMore,      // nothing complete yet
      GreetingDone,  // the greeting came (text: what it said): send the probe, then beginProbe()
      Reply,         // a complete reply: reply()/replySize(), of layout()
      GreetingRefused,  // the greeting was not 2xx (or no line at all): text names it
      Error,         // a reply that cannot be used (size, extra bytes): text says why
    };
    Kind kind = Kind::NeedMore;
    std::string text;
  };

  // A new connection: waits for the greeting.
  void reset();
  // Bytes from the connection.
  Result feed(const std::uint8_t* data, std::size_t n);
  // The probe `data` was sent (after GreetingDone). Bytes that came after the greeting count
  // towards its reply.
  Result beginProbe();
  // A later `data` was sent (Idle only).
  void beginPoll();
  // The driver's quiet period passed with no byte (Probing only; elsewhere NeedMore).
  Result quiet();

  Phase phase() const { return phase_; }
  // Whether the driver should (re)arm its quiet timer after this feed: probing with bytes in.
  bool wantsQuietTimer() const { return phase_ == Phase::Probing && !buffer_.empty(); }
  // The layout, once the probe reply fixed it.
  std::optional<Cs5Layout> layout() const { return layout_; }
  // The complete reply of the last Reply result (valid until the next call).
  const std::uint8_t* reply() const { return buffer_.data(); }
  std::size_t replySize() const { return reply_size_; }
  // Bytes of an unfinished reply (a connection ending now would truncate it).
  std::size_t partial() const;

 private:
  Result error(std::string text, Result::Kind kind = Result::Kind::Error);
  Result takeGreeting();
  Result checkProbe(bool quiet_passed);
  Result completeReply(std::size_t size);

  Phase phase_ = Phase::Greeting;
  Cs5LineSplitter greeting_;
  std::vector<std::string> greeting_lines_;
  std::vector<std::uint8_t> buffer_;
  std::size_t reply_size_ = 0;
  bool reply_taken_ = false;  // buffer_ holds a reply already returned
  std::optional<Cs5Layout> layout_;
  std::optional<Cs5Layout> known_layout_;  // the previous connection's, kept by reset()
};

}  // namespace emalive::protocol
