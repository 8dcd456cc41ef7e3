#include "server/cli/cli_support.hpp"

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "protocol/format_error.hpp"
#include "server/cli/commands.hpp"

namespace emalive::cli {

void addReservedCommand(CLI::App& app, const char* name, const char* description) {
  CLI::App* sub = app.add_subcommand(name, std::string(description) + " (not available yet)");
  sub->allow_extras();
  std::string n = name;
  sub->callback([n] { throw UsageError("'emalive " + n + "' is reserved and not implemented yet"); });
}

int runCli(int argc, char** argv) {
  CLI::App app{"emalive: real-time AG500 articulography for speech (formats, solver, rig, streaming)",
               "emalive"};
  app.set_version_flag("--version", EMALIVE_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  addSimulateCommand(app);
  addConvertCommand(app);
  addInfoCommand(app);
  addSolveCommand(app);
  addBiteplateCommand(app);
  addPalateCommand(app);
  addRecordCommand(app);
  addFakeDeviceCommand(app);
  addServeCommand(app);
  addAnimateCommand(app);
  addRegisterCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the parser's message and a hint to stderr
    return kExitUsageError;
  } catch (const UsageError& e) {
    std::cerr << "emalive: usage error: " << e.what() << "\n";
    return kExitUsageError;
  } catch (const protocol::FormatError& e) {
    std::cerr << "emalive: error: " << e.what() << "\n";
    return kExitDataError;
  } catch (const std::exception& e) {
    std::cerr << "emalive: error: " << e.what() << "\n";
    return kExitDataError;
  }
  return kExitOk;
}

}  // namespace emalive::cli
