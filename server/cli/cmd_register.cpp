// Placeholder until the issue that implements `emalive register` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addRegisterCommand(CLI::App& app) {
  addReservedCommand(app, "register", "place a speaker's own scans in the head frame");
}

}  // namespace emalive::cli
