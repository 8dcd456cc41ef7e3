#pragma once
// Per-address backoff after failed tokens (docs/security.md). A token check limited per
// connection lets a guesser reconnect and try thousands of tokens a second; here every address
// gets kFreeFailures failed tokens, then must wait before its next attempt is even checked:
// 1 s after the 5th failure, doubling with each further failure up to 60 s. A right token
// resets the address. Steady state: one guess a minute per address.
//
// Used by the hub's network thread only (no locking). Time is passed in, so it is testable.
#include <chrono>
#include <cstdint>
#include <string>
#include <unordered_map>

namespace emalive::server {

class AuthBackoff {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr int kFreeFailures = 5;
  static constexpr double kFirstWaitS = 1.0;
  static constexpr double kMaxWaitS = 60.0;
  // Addresses remembered at most; beyond, the one idle longest is forgotten first. An address
  // idle for kForgetAfterS is forgotten too.
  static constexpr std::size_t kMaxAddresses = 4096;
  static constexpr double kForgetAfterS = 600.0;

  // Seconds the address must still wait before a token from it is checked; 0: go ahead.
  double waitS(const std::string& address, Clock::time_point now) const;
  void failed(const std::string& address, Clock::time_point now);
  void succeeded(const std::string& address);

  std::uint64_t failuresTotal() const { return failures_total_; }
  std::uint64_t refusalsTotal() const { return refusals_total_; }
  void countRefusal() { ++refusals_total_; }
  std::size_t addresses() const { return by_address_.size(); }

 private:
  struct Entry {
    int failures = 0;
    Clock::time_point blocked_until{};
    Clock::time_point last_seen{};
  };
  void forgetOld(Clock::time_point now);

  std::unordered_map<std::string, Entry> by_address_;
  std::uint64_t failures_total_ = 0, refusals_total_ = 0;
};

}  // namespace emalive::server
