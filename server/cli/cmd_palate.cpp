// Placeholder until the issue that implements `emalive palate` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addPalateCommand(CLI::App& app) {
  addReservedCommand(app, "palate", "extract the palate contour from a palate-trace sweep");
}

}  // namespace emalive::cli
