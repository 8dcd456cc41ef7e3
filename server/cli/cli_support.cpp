#include "server/cli/cli_support.hpp"

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "protocol/format_error.hpp"
#include "server/cli/commands.hpp"
#include "server/log/log.hpp"

namespace emalive::cli {

namespace {

// --log-level on every command (and before one): our messages and WebSocket++'s go through one
// logger (server/log/log.hpp). Applied while parsing, before the command runs.
void addLogLevelOption(CLI::App& app) {
  app.add_option_function<std::string>(
         "--log-level",
         [](const std::string& name) {
           const auto level = logging::parseLevel(name);
           if (!level) throw UsageError("--log-level must be trace, debug, info, warn, error or off (got '" + name + "')");
           logging::setLevel(*level);
         },
         "messages at this level and above on stderr: trace, debug, info (default), warn, error, off "
         "(also $EMALIVE_LOG_LEVEL)")
      ->type_name("LEVEL");
}

}  // namespace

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
  addTargetsReportCommand(app);
  addLogLevelOption(app);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) addLogLevelOption(*sub);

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
