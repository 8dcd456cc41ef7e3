// Placeholder until the issue that implements `emalive record` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addRecordCommand(CLI::App& app) {
  addReservedCommand(app, "record", "record a frame source to .amp sweeps");
}

}  // namespace emalive::cli
