// Placeholder until the issue that implements `emalive convert` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addConvertCommand(CLI::App& app) {
  addReservedCommand(app, "convert", "convert between AG500/AG501 amp/pos, Carstens txt, EST_Track and BVH");
}

}  // namespace emalive::cli
