#include "server/cli/cli_source.hpp"

#include "drivers/source_uri.hpp"
#include "server/cli/cli_support.hpp"
#include "server/daemon/sim_generator.hpp"

namespace emalive::cli {

std::unique_ptr<drivers::FrameSource> openCliSource(const std::string& uri, std::unique_ptr<server::BuiltinSession>& builtin) {
  try {
    return server::openSimulatedOrDeviceSource(uri, nullptr, builtin);
  } catch (const drivers::SourceUriError& e) {
    throw UsageError(e.what());
  }
}

}  // namespace emalive::cli
