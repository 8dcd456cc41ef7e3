// Placeholder until the issue that implements `emalive animate` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addAnimateCommand(CLI::App& app) {
  addReservedCommand(app, "animate", "render a session through the tongue and jaw rig");
}

}  // namespace emalive::cli
