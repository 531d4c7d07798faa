#pragma once
// Subcommand registry of the `lvlin` command.
//
// Each app/cli/<name>_command.cpp registers itself at static-
// initialisation time:
//
//   static const bool registered_analyze = lvlin::cli::RegisterCommand(
//       [](CLI::App& app) -> lvlin::cli::Handler {
//         auto* sub = app.add_subcommand("analyze", "...");
//         auto opts = std::make_shared<AnalyzeOptions>();
//         sub->add_option(...);
//         return {sub, [opts] { return RunAnalyze(*opts); }};
//       });
//
// (Each source names its static after its command, registered_<name>, so
// that several sources can share one translation unit, as in a unity
// build.) The handler returns the exit status. main() maps a thrown InputError to
// exit status 2 and any other exception to 1, printing "lvlin: error: ...".

#include <CLI/CLI.hpp>
#include <functional>

namespace lvlin::cli {

struct Handler {
  CLI::App* subcommand = nullptr;
  std::function<int()> run;
};

using CommandSetup = std::function<Handler(CLI::App& app)>;

/// Adds a subcommand; returns true so it can initialise a static.
bool RegisterCommand(CommandSetup setup);

/// The registered setups, in registration order.
const std::vector<CommandSetup>& RegisteredCommands();

}  // namespace lvlin::cli
