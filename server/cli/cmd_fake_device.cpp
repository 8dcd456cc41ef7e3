// Placeholder until the issue that implements `emalive fake-device` lands: the name is reserved.
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addFakeDeviceCommand(CLI::App& app) {
  addReservedCommand(app, "fake-device", "play a session over the device link on a serial port or PTY");
}

}  // namespace emalive::cli
