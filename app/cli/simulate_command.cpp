// `lvlin simulate CASE.toml --out DIR [--t0 S] [--t1 S] [--step S]
//                [--method rk4|dopri] [--slices A,B,..] [--no-plots]`:
// nonlinear time simulation of the case with the GNC loop closed.
//
// Starts from the case's initial state at its [initial] time. A later --t0
// is reached by flying there first (the nominal flight, GNC closed, the same
// method and step; the way an [analysis] reference = "simulation" reaches
// its flight time), so the run starts from the state of that flight, not
// from the initial state with the thrust and mass of t0; a --t0 before the
// initial time is refused (the state there is unknown). Integrates from t0
// to t1 (default t0 + 20 s) with fixed-step RK4 (default step 1 ms) or
// adaptive Dormand-Prince, and writes into DIR (atomically: all or nothing):
//   signals.csv      every plant signal every 10 ms from t0, header name[unit]
//   attitude, pistons, alpha_local, hinge, modes (.png and .svg)
//                    time histories (app/simulation_plots.h), unless --no-plots
//   plots.gp         the gnuplot script of the figures, relative to DIR
// Plots need gnuplot on PATH; without it the run still succeeds and prints
// a warning. Bad input: exit 2, nothing written; so is a run of more than
// 1e8 integration steps or 1e7 logged rows (models/simulation.h).
#include <algorithm>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/command.h"
#include "app/case_file.h"
#include "app/simulation_plots.h"
#include "lib/closest_names.h"
#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/output_dir.h"
#include "models/launch_vehicle_plant.h"
#include "models/simulation.h"

namespace {

struct SimulateOptions {
  std::string case_file;
  std::string out_dir;
  std::optional<double> t0, t1;
  double step = 1e-3;
  std::string method = "rk4";
  std::vector<std::string> slices;
  bool no_plots = false;
};

// The slices whose local angles are drawn: those named by --slices, else
// five spread along the vehicle.
std::vector<lvlin::PlottedSlice> ChosenSlices(const lvlin::VehicleCase& vehicle, const std::vector<std::string>& names) {
  std::vector<lvlin::PlottedSlice> all;
  std::vector<std::string> known;
  for (const auto& s : vehicle.aero.slices) {
    all.push_back({s.name, s.station});
    known.push_back(s.name);
  }
  if (names.empty()) return lvlin::SpreadSlices(all);
  std::vector<lvlin::PlottedSlice> chosen;
  for (const std::string& n : names) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const lvlin::PlottedSlice& s) { return s.name == n; });
    if (it == all.end()) {
      std::string msg = "unknown slice '" + n + "'";
      msg += known.empty() ? std::string(" (the case has no [aero.slices])") : lvlin::ClosestKnownHint(n, known);
      throw lvlin::InputError({"", std::nullopt, "--slices"}, msg);
    }
    chosen.push_back(*it);
  }
  return chosen;
}

// The state at `t0`: the case's initial state at its initial time, or the
// nominal flight from there (options `s` but for the times and the log).
Eigen::VectorXd StartState(const lvlin::LaunchVehiclePlant& plant, const lvlin::SimulationOptions& s,
                           const std::string& case_file, long& steps, long& evaluations) {
  const lvlin::VehicleCase& vehicle = plant.vehicle();
  const double t_initial = vehicle.initial.time;
  if (s.t0 < t_initial)
    throw lvlin::InputError({"", std::nullopt, "--t0"},
                            lvlin::FormatNumber(s.t0) + " s is before the initial time of " + case_file + " (" +
                                lvlin::FormatNumber(t_initial) +
                                " s, [initial] time_s): the state before it is not known");
  if (s.t0 == t_initial) return plant.InitialState();
  lvlin::SimulationOptions fly = s;
  fly.t0 = t_initial;
  fly.t1 = s.t0;
  fly.log_interval = s.t0 - t_initial;  // the end points only
  fly.log_signals = {"body.speed"};
  lvlin::CheckSimulationOptions(fly, "the case's initial time", "--t0", "--step");
  const lvlin::SimulationResult r = lvlin::Simulate(plant, plant.InitialState(), fly);
  steps = r.steps;
  evaluations = r.evaluations;
  return r.final_state;
}

int RunSimulate(const SimulateOptions& o) {
  const lvlin::VehicleCase vehicle = lvlin::LoadCaseFile(o.case_file).vehicle;
  lvlin::CheckReplaceableOutputDir(o.out_dir, {o.case_file});
  lvlin::SimulationOptions s;
  s.t0 = o.t0.value_or(vehicle.initial.time);
  s.t1 = o.t1.value_or(s.t0 + 20.0);
  s.step = o.step;
  s.log_interval = 0.01;
  if (o.method == "rk4") {
    s.method = lvlin::SimulationOptions::Method::kRk4;
  } else if (o.method == "dopri") {
    s.method = lvlin::SimulationOptions::Method::kDormandPrince;
  } else {
    throw lvlin::InputError({"", std::nullopt, "--method"}, "must be rk4 or dopri, got '" + o.method + "'");
  }
  // Finite times, a positive step, and a run within the step and row bounds
  // (models/simulation.h), before any work.
  lvlin::CheckSimulationOptions(s, "--t0", "--t1", "--step");
  lvlin::SimulationPlotOptions plots;
  plots.slices = ChosenSlices(vehicle, o.slices);
  const lvlin::LaunchVehiclePlant plant(vehicle);
  long fly_steps = 0, fly_evaluations = 0;
  const Eigen::VectorXd x0 = StartState(plant, s, o.case_file, fly_steps, fly_evaluations);
  lvlin::AtomicOutputDir out(o.out_dir, {o.case_file});
  const lvlin::SimulationResult r = lvlin::Simulate(plant, x0, s);
  lvlin::WriteSimulationCsv(r, out.staging() / "signals.csv");
  if (!o.no_plots) {
    const lvlin::PlotResult drawn = lvlin::PlotSimulation(r, out.staging(), plots);
    for (const std::string& w : drawn.warnings) std::cerr << "lvlin: warning: " << w << "\n";
  }
  out.Commit();
  const double deg = 180.0 / std::numbers::pi;
  const long last = static_cast<long>(r.time.size()) - 1;
  std::cout << o.case_file << ": simulated " << lvlin::FormatNumber(s.t0) << " s to " << lvlin::FormatNumber(s.t1)
            << " s (" << r.steps << " steps, " << r.evaluations << " model evaluations)\n";
  if (fly_steps > 0)
    std::cout << "  flown from the initial time " << lvlin::FormatNumber(vehicle.initial.time) << " s to t0 first ("
              << fly_steps << " steps, " << fly_evaluations << " model evaluations)\n";
  std::cout << "  final altitude " << lvlin::FormatNumber(r.signals(last, r.column("body.altitude")), 4) << " m, speed "
            << lvlin::FormatNumber(r.signals(last, r.column("body.speed")), 4) << " m/s, pitch "
            << lvlin::FormatNumber(r.signals(last, r.column("body.pitch")) * deg, 4) << " deg\n"
            << "  output in " << o.out_dir << "\n";
  return 0;
}

const bool registered_simulate = lvlin::cli::RegisterCommand([](CLI::App& app) -> lvlin::cli::Handler {
  auto opts = std::make_shared<SimulateOptions>();
  auto* sub = app.add_subcommand("simulate", "Nonlinear time simulation of a case with the GNC loop closed");
  sub->add_option("case", opts->case_file, "case file (TOML)")->required();
  sub->add_option("--out", opts->out_dir, "output folder (signals.csv and plots)")->required();
  sub->add_option("--t0", opts->t0,
                  "start flight time (s), reached by flying from the case's initial time; default: the initial time");
  sub->add_option("--t1", opts->t1, "end flight time (s); default: t0 + 20 s");
  sub->add_option("--step", opts->step, "RK4 step / initial adaptive step (s)")->capture_default_str();
  sub->add_option("--method", opts->method, "rk4 or dopri")->capture_default_str();
  sub->add_option("--slices", opts->slices, "slices whose local angles are drawn (default: 5 along the vehicle)")
      ->delimiter(',');
  sub->add_flag("--no-plots", opts->no_plots, "write signals.csv only");
  return {sub, [opts] { return RunSimulate(*opts); }};
});

}  // namespace
