// Placeholder until the issue that implements `emalive solve` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addSolveCommand(CLI::App& app) {
  addReservedCommand(app, "solve", "solve sensor positions and orientations from AG500 amplitudes");
}

}  // namespace emalive::cli
