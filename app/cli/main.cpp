// The `lvlin` command: dispatches to the subcommands in app/cli/.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "app/cli/command.h"
#include "lib/errors.h"
#include "lib/output_dir.h"
#include "lib/toml_reader.h"
#include "lib/version.h"

namespace lvlin::cli {

static std::vector<CommandSetup>& Registry() {
  static std::vector<CommandSetup> setups;
  return setups;
}

bool RegisterCommand(CommandSetup setup) {
  Registry().push_back(std::move(setup));
  return true;
}

const std::vector<CommandSetup>& RegisteredCommands() { return Registry(); }

}  // namespace lvlin::cli

int main(int argc, char** argv) {
  lvlin::InstallOutputCleanupOnSignals();  // before any thread starts
  CLI::App app{"lvlin: launch-vehicle thrust-vector-control linear analysis"};
  app.set_version_flag("--version", std::string("lvlin ") + lvlin::kVersion);
  app.require_subcommand(1);
  std::vector<lvlin::cli::Handler> handlers;
  for (const auto& setup : lvlin::cli::RegisteredCommands()) handlers.push_back(setup(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" that exit 0: CLI11 prints them.
    if (e.get_exit_code() == 0) return app.exit(e);
    // Anything else is bad input, said in lvlin's one-line form.
    std::string help = "lvlin --help";
    for (const CLI::App* sub : app.get_subcommands()) help = "lvlin " + sub->get_name() + " --help";
    std::cerr << "lvlin: error: " << e.what() << " (see " << help << ")\n";
    return lvlin::kExitBadInput;
  }
  try {
    for (const auto& h : handlers)
      if (h.subcommand && h.subcommand->parsed()) return h.run();
  } catch (const lvlin::InputError& e) {
    std::cerr << "lvlin: error: " << lvlin::WithCaseFileLine(e).what() << "\n";
    return lvlin::kExitBadInput;
  } catch (const lvlin::PoleError& e) {
    // A requested frequency on a pole of the model: the grid or the model
    // has to change, as for bad input.
    std::cerr << "lvlin: error: " << e.what() << "\n";
    return lvlin::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lvlin: internal error: " << e.what() << "\n";
    return lvlin::kExitInternalError;
  }
  return lvlin::kExitInternalError;
}
