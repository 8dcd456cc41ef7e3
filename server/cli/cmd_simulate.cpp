// Placeholder until the issue that implements `emalive simulate` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addSimulateCommand(CLI::App& app) {
  addReservedCommand(app, "simulate", "synthesise a 12-channel AG500 session with ground truth");
}

}  // namespace emalive::cli
