#include "server/hub/auth_backoff.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::server {

double AuthBackoff::waitS(const std::string& address, Clock::time_point now) const {
  const auto it = by_address_.find(address);
  if (it == by_address_.end() || it->second.blocked_until <= now) return 0.0;
  return std::chrono::duration<double>(it->second.blocked_until - now).count();
}

void AuthBackoff::failed(const std::string& address, Clock::time_point now) {
  ++failures_total_;
  if (by_address_.size() >= kMaxAddresses && !by_address_.count(address)) forgetOld(now);
  Entry& e = by_address_[address];
  e.last_seen = now;
  if (++e.failures < kFreeFailures) return;
  const double wait = std::min(kMaxWaitS, kFirstWaitS * std::exp2(std::min(e.failures - kFreeFailures, 16)));
  e.blocked_until = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait));
}

void AuthBackoff::succeeded(const std::string& address) { by_address_.erase(address); }

void AuthBackoff::forgetOld(Clock::time_point now) {
  const auto idle = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kForgetAfterS));
  for (auto it = by_address_.begin(); it != by_address_.end();)
    it = now - it->second.last_seen > idle && it->second.blocked_until <= now ? by_address_.erase(it) : std::next(it);
  if (by_address_.size() < kMaxAddresses) return;
  const auto oldest = std::min_element(by_address_.begin(), by_address_.end(), [](const auto& a, const auto& b) {
    return a.second.last_seen < b.second.last_seen;
  });
  by_address_.erase(oldest);
}

}  // namespace emalive::server
