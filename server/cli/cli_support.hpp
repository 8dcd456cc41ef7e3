#pragma once
// Shared pieces of the `emalive` command line: the error kinds that map to exit codes, and the
// entry point. Exit codes are a contract: 0 success, 1 data error, 2 usage error.
#include <stdexcept>
#include <string>

namespace CLI {
class App;
}

namespace emalive::cli {

constexpr int kExitOk = 0;
constexpr int kExitDataError = 1;
constexpr int kExitUsageError = 2;

// Wrong use of the command line that the parser could not see (e.g. conflicting options,
// an unknown format name). Exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Input data that cannot be processed (protocol::FormatError is one too). Exit code 1.
struct DataError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses argv, runs the chosen subcommand, prints errors on stderr and returns the exit code.
int runCli(int argc, char** argv);

}  // namespace emalive::cli
