// Placeholder until the issue that implements `emalive info` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addInfoCommand(CLI::App& app) {
  addReservedCommand(app, "info", "print a file's format, channels, rate, samples and header keys");
}

}  // namespace emalive::cli
