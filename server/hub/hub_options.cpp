#include "protocol/config_check.hpp"
#include "server/hub/hub_types.hpp"

namespace emalive::server {

using protocol::requireInRange;
using protocol::requireIntegerInRange;

void AccessTokens::validate(const std::string& file) const {
  // 16 characters: far beyond guessing through the per-address backoff (docs/security.md).
  if (!viewer_token.empty() && viewer_token.size() < 16)
    throw protocol::FormatError::inFile(file, "key 'security.viewer_token': at least 16 characters", "a shorter token");
  if (!control_token.empty() && control_token.size() < 16)
    throw protocol::FormatError::inFile(file, "key 'security.control_token': at least 16 characters", "a shorter token");
}

void ClientLimits::validate(const std::string& file) const {
  requireIntegerInRange(file, "limits.max_clients", static_cast<std::int64_t>(max_clients), 1, 100000);
  requireIntegerInRange(file, "limits.max_message_bytes", static_cast<std::int64_t>(max_message_bytes), 1024, 16 << 20);
  requireInRange(file, "limits.messages_per_s", messages_per_s, 1, 100000);
  requireInRange(file, "limits.message_burst", message_burst, 1, 100000);
  requireIntegerInRange(file, "limits.client_buffer_bytes", static_cast<std::int64_t>(client_buffer_bytes), 1024, 1 << 30);
  requireInRange(file, "limits.slow_client_close_s", slow_client_close_s, 0.1, 3600);
  requireInRange(file, "limits.ping_interval_s", ping_interval_s, 0.1, 3600);
  requireInRange(file, "limits.pong_timeout_s", pong_timeout_s, 0.1, 3600);
  if (pong_timeout_s < ping_interval_s)
    throw protocol::FormatError::inFile(file, "key 'limits.pong_timeout_s': at least limits.ping_interval_s",
                                        protocol::formatNumber(pong_timeout_s));
}

}  // namespace emalive::server
