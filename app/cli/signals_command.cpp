// `lvlin signals CASE.toml`: what the plant of a case lets a request name.
//
// Builds the case's plant (every check of `lvlin check`) and prints, from
// its signal registry (lib/signals.h) and its state (lib/system.h):
//   signals  every scalar signal, "name  unit  meaning": each may be named
//            as an input point, an output point or an opening of an
//            [analysis] request or of `lvlin run` (docs/design.md);
//   groups   the vector signals (a name standing for several signals) and
//            their members;
//   loops    the loops the case analyses: loop name, where it is broken
//            (input and output) and what else is opened;
//   states   the tangent coordinates, the states of every linear model
//            (name, unit, meaning);
// then the default request of the main model (inputs, outputs, openings).
// Exit 0; a bad case: "lvlin: error: file:line: key: problem", exit 2.
// Writes no file.
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/case_file.h"
#include "app/cli/command.h"
#include "app/run_case.h"
#include "lib/format_number.h"
#include "models/launch_vehicle_plant.h"

namespace {

struct SignalsOptions {
  std::string case_file;
};

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "(none)" : s;
}

// "name  unit  meaning" rows with the name and unit columns aligned.
void PrintTable(const std::vector<lvlin::SignalSpec>& specs) {
  std::size_t name_width = 4, unit_width = 4;
  for (const auto& s : specs) {
    name_width = std::max(name_width, s.name.size());
    unit_width = std::max(unit_width, s.unit.size());
  }
  auto row = [&](const std::string& a, const std::string& b, const std::string& c) {
    std::cout << "  " << a << std::string(name_width - a.size() + 2, ' ') << b
              << std::string(unit_width - b.size() + 2, ' ') << c << "\n";
  };
  row("name", "unit", "meaning");
  for (const auto& s : specs) row(s.name, s.unit, s.description);
}

int RunSignals(const SignalsOptions& opts) {
  const lvlin::CaseFile case_file = lvlin::LoadCaseFile(opts.case_file);
  const lvlin::VehicleCase& vehicle = case_file.vehicle;
  const lvlin::LaunchVehiclePlant plant(vehicle);
  const lvlin::SignalRegistry& reg = plant.signals();
  const std::vector<lvlin::LoopSpec> loops = lvlin::LoopSpecs(vehicle, case_file.analysis);
  std::cout << opts.case_file << ": " << lvlin::Counted(reg.size(), "signal") << ", "
            << lvlin::Counted(static_cast<long long>(reg.group_names().size()), "group") << ", "
            << lvlin::Counted(static_cast<long long>(loops.size()), "loop") << ", "
            << lvlin::Counted(plant.num_tangent(), "state") << "\n";

  std::cout << "\nSignals (each one an input point, an output point or an opening of a request):\n";
  PrintTable(reg.specs());

  std::cout << "\nGroups (one name for several signals, wherever a signal may be named):\n";
  std::vector<lvlin::SignalSpec> groups;
  for (const std::string& g : reg.group_names()) {
    std::vector<std::string> members;
    for (int id : reg.group_members(g)) members.push_back(reg.spec(id).name);
    groups.push_back({g, "", Join(members)});
  }
  PrintTable(groups);

  std::cout << "\nLoops (broken at the input, measured at the output, with these openings):\n";
  std::vector<lvlin::SignalSpec> loop_rows;
  for (const lvlin::LoopSpec& l : loops)
    loop_rows.push_back({l.name, "", "in " + l.input + ", out " + l.output + ", openings " + Join(l.openings)});
  PrintTable(loop_rows);

  std::cout << "\nStates (of every linear model; tangent coordinates of the nonlinear state):\n";
  PrintTable(plant.tangent_specs());

  const lvlin::LinearizationRequest main = lvlin::MainRequest(vehicle, case_file.analysis);
  std::cout << "\nMain model of this case: inputs " << Join(main.inputs) << "; outputs " << Join(main.outputs)
            << "; openings " << Join(main.openings) << "\n";
  return 0;
}

const bool registered_signals = lvlin::cli::RegisterCommand([](CLI::App& app) -> lvlin::cli::Handler {
  auto* sub = app.add_subcommand("signals", "List the signals, groups, loops and states of a case's plant");
  auto opts = std::make_shared<SignalsOptions>();
  sub->add_option("case", opts->case_file, "case file (TOML)")->required();
  return {sub, [opts] { return RunSignals(*opts); }};
});

}  // namespace
