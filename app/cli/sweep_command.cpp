// `lvlin sweep CASE.toml --out DIR [--jobs N] [--no-plots] [--save-models] [--strict]`:
// every loop's margins and CSI verdicts at every flight time of the case's
// [sweep] section (app/sweep.h), from one nominal flight.
//
// Exit status: 0 done (whatever the verdicts); 3 with --strict when a point
// failed or a verdict is a fail; 2 bad input (nothing written); 1 internal.
#include <iostream>
#include <memory>
#include <string>

#include "app/case_file.h"
#include "app/cli/command.h"
#include "app/parallel_for.h"
#include "app/sweep.h"
#include "lib/format_number.h"
#include "lib/output_dir.h"

namespace lvlin::cli {
namespace {

struct SweepCommandOptions {
  std::string case_file, out;
  int jobs = 0;
  bool no_plots = false, save_models = false, strict = false;
};

int RunSweepCommand(const SweepCommandOptions& opt) {
  CheckJobsOption(opt.jobs);
  const CaseFile c = LoadCaseFile(opt.case_file);
  CheckReplaceableOutputDir(opt.out, {opt.case_file});
  SweepOptions so;
  so.run.criteria = c.criteria;
  so.jobs = opt.jobs;
  so.plots = !opt.no_plots;
  so.save_models = opt.save_models || (c.sweep && c.sweep->save_models);
  const SweepResult r = RunSweep(c, so);
  for (const std::string& w : WriteSweepOutput(r, c, opt.out, so)) std::cerr << "lvlin: warning: " << w << "\n";
  std::size_t failed = 0, fails = 0;
  for (const SweepPoint& p : r.points) {
    if (p.status != "ok") ++failed;
    for (const LoopVerdict& v : p.verdicts) fails += v.pass ? 0 : 1;
  }
  std::cout << "lvlin sweep: wrote " << opt.out << ": " << Counted(static_cast<long long>(r.points.size()), "flight time")
            << ", nominal flight " << FormatNumber(r.nominal_flight_seconds, 3) << " s, points "
            << FormatNumber(r.points_seconds, 3) << " s on " << ResolveJobsText(opt.jobs) << "; "
            << Counted(failed, "failed point") << ", " << Counted(fails, "failing loop verdict") << "\n";
  return opt.strict && !r.all_pass ? kExitVerdictFailed : 0;
}

const bool registered_sweep = RegisterCommand([](CLI::App& app) -> Handler {
  auto opts = std::make_shared<SweepCommandOptions>();
  auto* sub = app.add_subcommand("sweep",
                                 "Margins and CSI verdicts of every loop at every flight time of the case's [sweep] "
                                 "section, from one nominal flight; tables and plots into DIR");
  sub->add_option("case", opts->case_file, "Case file (TOML) with a [sweep] section")->required();
  sub->add_option("--out", opts->out, "Output folder (written atomically)")->required();
  sub->add_option("--jobs", opts->jobs, "Cores: flight times analysed at a time, one on each (0: every core)");
  sub->add_flag("--no-plots", opts->no_plots, "Write no plots");
  sub->add_flag("--save-models", opts->save_models, "Also write every point's linear models (models/t<time>/)");
  sub->add_flag("--strict", opts->strict, "Exit 3 when a point fails or any loop verdict is a fail");
  return {sub, [opts] { return RunSweepCommand(*opts); }};
});

}  // namespace
}  // namespace lvlin::cli
