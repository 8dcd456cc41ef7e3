// Placeholder until the issue that implements `emalive serve` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addServeCommand(CLI::App& app) {
  addReservedCommand(app, "serve", "run the live daemon: pipeline, WebSocket and HTTP streaming, viewer");
}

}  // namespace emalive::cli
