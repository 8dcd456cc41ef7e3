#include "protocol/device/cs5_client_stream.hpp"

namespace emalive::protocol {
namespace {

// Starts with three digits and holds a line end: a text reply, not a binary one.
bool looksLikeText(const std::vector<std::uint8_t>& b) {
  if (b.size() < 4) return false;
  for (int i = 0; i < 3; ++i)
    if (b[static_cast<std::size_t>(i)] < '0' || b[static_cast<std::size_t>(i)] > '9') return false;
  for (std::uint8_t c : b)
    if (c == '\n') return true;
  return false;
}

std::string firstLine(const std::vector<std::uint8_t>& b) {
  std::string s;
  for (std::uint8_t c : b) {
    if (c == '\n' || c == '\r') break;
    s += static_cast<char>(c);
  }
  return s;
}

}  // namespace

void Cs5ClientStream::reset() {
  greeting_.clear();
  greeting_lines_.clear();
  buffer_.clear();
  reply_size_ = 0;
  reply_taken_ = false;
  // The layout of the last connection is kept as a guess for this one (see checkProbe), unless
  // that connection ended in an error.
  if (layout_ && phase_ != Phase::Failed) known_layout_ = layout_;
  layout_.reset();
  phase_ = Phase::Greeting;
}

std::size_t Cs5ClientStream::partial() const {
  if (reply_taken_) return 0;
  if (phase_ == Phase::Probing || phase_ == Phase::AwaitingReply) return buffer_.size();
  return 0;
}

Cs5ClientStream::Result Cs5ClientStream::error(std::string text, Result::Kind kind) {
  phase_ = Phase::Failed;
  known_layout_.reset();  // after any error the next connection probes with the quiet period
  buffer_.clear();
  reply_taken_ = false;
  return {kind, std::move(text)};
}

Cs5ClientStream::Result Cs5ClientStream::completeReply(std::size_t size) {
  reply_size_ = size;
  reply_taken_ = true;
  phase_ = Phase::Idle;
  return {Result::Kind::Reply, {}};
}

Cs5ClientStream::Result Cs5ClientStream::feed(const std::uint8_t* data, std::size_t n) {
  if (reply_taken_) {
    buffer_.clear();
    reply_taken_ = false;
  }
  switch (phase_) {
    case Phase::Greeting: {
      // Line by line, so that whatever follows the greeting stays unread.
      greeting_.feed(data, n);
      return takeGreeting();
    }
    case Phase::GreetingDone:
      buffer_.insert(buffer_.end(), data, data + n);
      if (buffer_.size() > kCs5LargestReplyBytes)
        return error(std::to_string(buffer_.size()) + " bytes after the greeting before any command");
      return {};
    case Phase::Probing:
      buffer_.insert(buffer_.end(), data, data + n);
      return checkProbe(false);
    case Phase::AwaitingReply: {
      buffer_.insert(buffer_.end(), data, data + n);
      const std::size_t want = cs5LayoutInfo(*layout_).reply_bytes;
      if (buffer_.size() > want)
        return error("data reply longer than the layout's: " + std::to_string(buffer_.size() - want) +
                     " bytes beyond the " + std::to_string(want) + "-byte reply (" + cs5LayoutDescription(*layout_) + ")");
      if (buffer_.size() == want) return completeReply(want);
      return {};
    }
    case Phase::Idle: {
      buffer_.assign(data, data + n);
      const std::size_t want = layout_ ? cs5LayoutInfo(*layout_).reply_bytes : 0;
      std::string what = std::to_string(n) + " unexpected bytes after the " + std::to_string(want) +
                         "-byte reply, before the next poll (a reply longer than the layout's)";
      if (looksLikeText(buffer_)) what += ": text '" + cs5Printable(firstLine(buffer_)) + "'";
      return error(what);
    }
    case Phase::Failed:
      return {};
  }
  return {};
}

Cs5ClientStream::Result Cs5ClientStream::takeGreeting() {
  // Only the greeting's own lines are taken from the splitter; the rest stays pending.
  while (auto line = greeting_.next()) {
    if (line->empty() && greeting_lines_.empty()) continue;
    greeting_lines_.push_back(*line);
    const std::optional<Cs5StatusLine> status = parseCs5StatusLine(*line);
    if (status && status->more) continue;
    Cs5Reply reply;
    reply.lines = greeting_lines_;
    reply.code = status ? status->code : 0;
    reply.text = status ? status->text : *line;
    greeting_lines_.clear();
    const std::string err = cs5GreetingError(reply);
    if (!err.empty()) return error(err, Result::Kind::GreetingRefused);
    const std::string rest = greeting_.takePending();
    buffer_.assign(rest.begin(), rest.end());
    phase_ = Phase::GreetingDone;
    return {Result::Kind::GreetingDone, reply.summary()};
  }
  if (greeting_.overlong())
    return error("no greeting: more than " + std::to_string(kCs5MaxLineBytes) + " bytes without a line end",
                 Result::Kind::GreetingRefused);
  return {};
}

Cs5ClientStream::Result Cs5ClientStream::beginProbe() {
  if (phase_ != Phase::GreetingDone) return {};
  phase_ = Phase::Probing;
  return checkProbe(false);
}

void Cs5ClientStream::beginPoll() {
  if (phase_ != Phase::Idle) return;
  if (reply_taken_) {
    buffer_.clear();
    reply_taken_ = false;
  }
  phase_ = Phase::AwaitingReply;
}

Cs5ClientStream::Result Cs5ClientStream::quiet() {
  if (phase_ != Phase::Probing || reply_taken_) return {};
  return checkProbe(true);
}

Cs5ClientStream::Result Cs5ClientStream::checkProbe(bool quiet_passed) {
  const std::size_t n = buffer_.size();
  const bool text = looksLikeText(buffer_);
  if (n > kCs5LargestReplyBytes)
    return error("reply to 'data' longer than the largest layout: " + std::to_string(n) + " bytes (expected " +
                 cs5ValidSizesText() + ")" + (text ? "; it is text: '" + cs5Printable(firstLine(buffer_)) + "'" : ""));
  if (n == kCs5LargestReplyBytes) {
    layout_ = Cs5Layout::Ag501x24;
    return completeReply(n);
  }
  // A reconnection to the same device: a reply of the size its layout had is taken at once, so
  // that a reconnect does not cost the quiet period's samples. Should the device have been
  // reconfigured to a larger layout, the rest of its reply is "bytes beyond a reply", an error
  // that forgets the guess, and the next connection probes properly.
  if (known_layout_ && n == cs5LayoutInfo(*known_layout_).reply_bytes) {
    layout_ = known_layout_;
    return completeReply(n);
  }
  if (!quiet_passed) return {};
  // The size decides first: a binary reply may start with three digit bytes and hold a 0x0A.
  if (auto l = cs5LayoutForSize(n)) {
    layout_ = *l;
    return completeReply(n);
  }
  if (text)
    return error("cs5recorder answered 'data' with text: '" + cs5Printable(firstLine(buffer_)) + "' (" +
                 std::to_string(n) + " bytes; expected a binary reply of " + cs5ValidSizesText() + ")");
  if (n < kCs5SmallestReplyBytes) return {};  // a slow reply: the silence watchdog bounds the wait
  return error("reply to 'data' of " + std::to_string(n) + " bytes: expected " + cs5ValidSizesText());
}

}  // namespace emalive::protocol
