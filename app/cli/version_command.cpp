// `lvlin version`: prints the version (same as --version).
#include <iostream>

#include "app/cli/command.h"
#include "lib/version.h"

namespace {
const bool registered_version = lvlin::cli::RegisterCommand([](CLI::App& app) -> lvlin::cli::Handler {
  auto* sub = app.add_subcommand("version", "Print the lvlin version");
  return {sub, [] {
            std::cout << "lvlin " << lvlin::kVersion << "\n";
            return 0;
          }};
});
}  // namespace
