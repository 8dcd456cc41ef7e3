// Fuzz target: the daemon configuration loader (server/daemon/daemon_config). Any input must
// either parse into a config that passes validation or throw FormatError, nothing else.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "protocol/format_error.hpp"
#include "server/daemon/daemon_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  emalive::server::DaemonConfig config;
  try {
    config = emalive::server::parseDaemonConfig(j, "fuzz.json");
  } catch (const emalive::protocol::FormatError&) {
    return 0;
  }
  // What parsed is valid, and its JSON form parses back to the same configuration.
  try {
    config.validate("fuzz.json");
    if (emalive::server::toJson(emalive::server::parseDaemonConfig(emalive::server::toJson(config), "again")) !=
        emalive::server::toJson(config))
      std::abort();
  } catch (const emalive::protocol::FormatError&) {
    std::abort();
  }
  return 0;
}
