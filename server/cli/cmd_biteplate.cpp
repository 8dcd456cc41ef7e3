// Placeholder until the issue that implements `emalive biteplate` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addBiteplateCommand(CLI::App& app) {
  addReservedCommand(app, "biteplate", "compute the occlusal-plane head frame from a bite-plate sweep");
}

}  // namespace emalive::cli
