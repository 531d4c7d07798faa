// The `lvlin` command. Subcommands register themselves from cli/*.cpp.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "lib/errors.h"
#include "lib/version.h"

int main(int argc, char** argv) {
  CLI::App app{"lvlin: launch-vehicle thrust-vector-control linear analysis"};
  app.set_version_flag("--version", std::string("lvlin ") + lvlin::kVersion);
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : lvlin::kExitBadInput;
  }
  return 0;
}
