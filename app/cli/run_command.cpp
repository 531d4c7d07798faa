// `lvlin run CASE.toml --out DIR [--no-plots]`
//
// The main job: load and check the case, build the nonlinear plant, trim it
// at the case's flight time, linearise the main request (default: TVC
// closed, GNC open at gnc.piston_cmd) and one model per analysis loop (GNC
// pitch/yaw, actuator loops), then write into DIR, atomically:
//   model_main/, model_<loop>/   .mat, .json, Matrix Market, CSV exports
//   report.json, report.md       eigen table, Bode pairs, margins at every
//                                crossing, trim point, residuals
//   *.png, *.svg                 Bode, Nichols per loop, pole map
// (analysis/run_case.h). Exit status 0 on success, 2 on bad input (a bad
// case, an unknown signal, a trim that does not converge: nothing written),
// 1 on an internal error.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "app/cli/command.h"
#include "app/loop_verdict.h"
#include "app/run_case.h"
#include "lib/output_dir.h"
#include "lib/format_number.h"
#include "app/case_file.h"

namespace lvlin::cli {
namespace {

struct RunOptions {
  std::string case_file;
  std::string out;
  bool no_plots = false;
  bool strict = false;
};

int Run(const RunOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  CheckReplaceableOutputDir(opt.out, {opt.case_file});  // before minutes of work, not after
  CaseFile case_file = LoadCaseFile(opt.case_file);
  VehicleCase& vehicle = case_file.vehicle;
  if (vehicle.source_file.empty()) vehicle.source_file = opt.case_file;
  RunCaseOptions ro;
  ro.criteria = case_file.criteria;
  ro.plots = !opt.no_plots;
  ro.closed_loop_responses = true;
  RunCaseResult result = RunCase(vehicle, case_file.analysis, ro);
  const std::vector<std::string> warnings = WriteRunOutput(result, opt.out, ro);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const auto& w : warnings) std::cerr << "lvlin: warning: " << w << "\n";
  const LinearModel& m = result.main.model;
  std::cout << "lvlin run: wrote " << opt.out << ": trimmed at t = " << FormatNumber(m.provenance.flight_time_s, 4)
            << " s (residual " << FormatNumber(result.trim.trimmed_residual_norm, 2) << " 1/s, "
            << Counted(result.trim.iterations, "iteration") << "); main model " << Counted(m.num_states(), "state")
            << ", " << Counted(m.num_inputs(), "input") << ", " << Counted(m.num_outputs(), "output") << "; "
            << Counted(static_cast<long long>(result.loops.size()), "loop") << "; "
            << Counted(result.model_evaluations, "model evaluation") << "; " << FormatNumber(seconds, 3) << " s\n";
  return opt.strict && !AllPass(LoopVerdicts(result)) ? kExitVerdictFailed : 0;
}

const bool registered_run = RegisterCommand([](CLI::App& app) -> Handler {
  auto opts = std::make_shared<RunOptions>();
  auto* sub = app.add_subcommand(
      "run",
      "Trim and linearise a case (TVC closed, GNC open), export the models and write the "
      "analysis report and plots into DIR");
  sub->add_option("case", opts->case_file, "Case file (TOML)")->required();
  sub->add_option("--out", opts->out, "Output folder (replaced atomically)")->required();
  sub->add_flag("--no-plots", opts->no_plots, "Write no plots (numbers only)");
  sub->add_flag("--strict", opts->strict, "Exit 3 when any loop verdict is a fail (a CI gate)");
  return {sub, [opts] { return Run(*opts); }};
});

}  // namespace
}  // namespace lvlin::cli
