// `lvlin simulate CASE.toml --out DIR [--t0 S] [--t1 S] [--step S] [--method rk4|dopri]`:
// nonlinear time simulation of the case with the GNC loop closed.
//
// Starts from the case's initial state (flight time t0, default the case's
// [initial] time), integrates to t1 (default t0 + 20 s) with fixed-step RK4
// (default step 1 ms) or adaptive Dormand-Prince, and writes into DIR
// (atomically: all or nothing):
//   signals.csv      every plant signal every 10 ms, header name[unit]
//   yaw.png/.svg     actual vs desired attitude (body.yaw, gnc.yaw_ref, and pitch)
//   pistons.png/.svg piston positions and commands
//   alpha.png/.svg   angle of attack and sideslip
//   hinge_torque.png/.svg nozzle hinge torques
// Plots need gnuplot on PATH; without it the run still succeeds and prints
// a warning. Bad input: exit 2, nothing written; so is a run of more than
// 1e8 integration steps or 1e7 logged rows (models/simulation.h).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/cli/command.h"
#include "lib/errors.h"
#include "lib/output_dir.h"
#include "app/case_file.h"
#include "models/launch_vehicle_plant.h"
#include "models/simulation.h"

namespace {

struct SimulateOptions {
  std::string case_file;
  std::string out_dir;
  std::optional<double> t0, t1;
  double step = 1e-3;
  std::string method = "rk4";
};

struct PlotSpec {
  std::string file, title, ylabel;
  double scale;  // multiplies the SI value (e.g. 180/pi for degrees)
  std::vector<std::string> signals;
};

bool HaveGnuplot() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

// One PNG and one SVG per plot, from columns of signals.csv. plots.gp names
// its files relative to the output folder, so it reruns there
// (`cd DIR && gnuplot plots.gp`) after the folder has moved into place.
void WritePlots(const lvlin::SimulationResult& r, const std::filesystem::path& dir,
                const std::vector<PlotSpec>& plots) {
  std::ofstream gp(dir / "plots.gp");
  gp << "set datafile separator ','\nset grid\nset key outside bottom center horizontal\n"
        "set xlabel 'flight time (s)'\n";
  for (const PlotSpec& p : plots) {
    for (const char* term : {"pngcairo size 1000,600", "svg size 1000,600"}) {
      const std::string ext = std::string(term).rfind("png", 0) == 0 ? ".png" : ".svg";
      gp << "set terminal " << term << "\nset output '" << p.file << ext << "'\n";
      gp << "set title '" << p.title << "'\nset ylabel '" << p.ylabel << "'\nplot ";
      for (size_t i = 0; i < p.signals.size(); ++i) {
        const int col = r.column(p.signals[i]) + 2;  // column 1 is time
        gp << (i ? ", " : "") << "'signals.csv' every ::1 using 1:($" << col
           << "*" << p.scale << ") with lines lw 2 title '" << p.signals[i] << "'";
      }
      gp << "\nunset output\n";
    }
  }
  gp.close();
  const std::string cmd = "cd '" + dir.string() + "' && gnuplot plots.gp 2>&1";
  if (std::system(cmd.c_str()) != 0) std::cerr << "lvlin: warning: gnuplot failed; plots incomplete\n";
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
  const lvlin::LaunchVehiclePlant plant(vehicle);
  lvlin::AtomicOutputDir out(o.out_dir, {o.case_file});
  const lvlin::SimulationResult r = lvlin::Simulate(plant, plant.StateFrom(vehicle.initial), s);
  lvlin::WriteSimulationCsv(r, out.staging() / "signals.csv");
  const double deg = 180.0 / 3.14159265358979323846;
  if (HaveGnuplot()) {
    WritePlots(r, out.staging(),
               {{"yaw", "attitude: actual vs desired", "angle (deg)", deg,
                 {"body.yaw", "gnc.yaw_ref", "body.pitch", "gnc.pitch_ref"}},
                {"pistons", "piston positions and commands", "stroke (m)", 1.0,
                 {"piston1.pos", "piston1.cmd", "piston2.pos", "piston2.cmd"}},
                {"alpha", "aerodynamic angles", "angle (deg)", deg, {"aero.alpha", "aero.beta"}},
                {"hinge_torque", "nozzle hinge torque (LV on nozzle, B axes)", "torque (N m)", 1.0,
                 {"nozzle.hinge_torque.y", "nozzle.hinge_torque.z"}}});
  } else {
    std::cerr << "lvlin: warning: gnuplot not found; no plots written\n";
  }
  out.Commit();
  const long last = static_cast<long>(r.time.size()) - 1;
  std::cout << o.case_file << ": simulated " << s.t0 << " s to " << s.t1 << " s (" << r.steps << " steps, "
            << r.evaluations << " model evaluations)\n"
            << "  final altitude " << r.signals(last, r.column("body.altitude")) << " m, speed "
            << r.signals(last, r.column("body.speed")) << " m/s, pitch "
            << r.signals(last, r.column("body.pitch")) * deg << " deg\n"
            << "  output in " << o.out_dir << "\n";
  return 0;
}

const bool registered = lvlin::cli::RegisterCommand([](CLI::App& app) -> lvlin::cli::Handler {
  auto opts = std::make_shared<SimulateOptions>();
  auto* sub = app.add_subcommand("simulate", "Nonlinear time simulation of a case with the GNC loop closed");
  sub->add_option("case", opts->case_file, "case file (TOML)")->required();
  sub->add_option("--out", opts->out_dir, "output folder (signals.csv and plots)")->required();
  sub->add_option("--t0", opts->t0, "start flight time (s); default: the case's initial time");
  sub->add_option("--t1", opts->t1, "end flight time (s); default: t0 + 20 s");
  sub->add_option("--step", opts->step, "RK4 step / initial adaptive step (s)")->capture_default_str();
  sub->add_option("--method", opts->method, "rk4 or dopri")->capture_default_str();
  return {sub, [opts] { return RunSimulate(*opts); }};
});

}  // namespace
