#pragma once
// Every `emalive` subcommand, one adder per cmd_<name>.cpp. Each adder registers its subcommand
// (options, --help text) and the callback that runs it; callbacks throw UsageError/DataError.
namespace CLI {
class App;
}

namespace emalive::cli {

void addSimulateCommand(CLI::App& app);    // synthesise an AG500 session
void addConvertCommand(CLI::App& app);     // between the field's formats
void addInfoCommand(CLI::App& app);        // describe a file
void addSolveCommand(CLI::App& app);       // amplitudes -> positions
void addBiteplateCommand(CLI::App& app);   // head frame from a bite-plate sweep
void addPalateCommand(CLI::App& app);      // palate contour from a trace sweep
void addRecordCommand(CLI::App& app);      // record a source to .amp sweeps
void addFakeDeviceCommand(CLI::App& app);  // play a session over the device link
void addServeCommand(CLI::App& app);       // the daemon
void addAnimateCommand(CLI::App& app);     // render a session through the rig
void addRegisterCommand(CLI::App& app);    // place a speaker's scans in the head frame
void addTargetsReportCommand(CLI::App& app);  // summarise a biofeedback log

}  // namespace emalive::cli
