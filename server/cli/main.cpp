#include "server/cli/cli_support.hpp"

int main(int argc, char** argv) { return emalive::cli::runCli(argc, argv); }
