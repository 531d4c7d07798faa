// `lvlin montecarlo CASE.toml --out DIR [--jobs N] [--seed S] [--samples N]
//                   [--shard K/N] [--sample I] [--no-plots] [--strict]`
// and `lvlin merge PART... --out DIR`: Monte Carlo campaigns (app/montecarlo.h).
//
// DIR is written as samples finish and resumed by the same command; the
// tables appear when every sample is present (a shard holds only its own:
// merge the parts). Exit status: 0 done; 3 with --strict when a sample
// fails; 2 bad input (a bad [montecarlo] section, another campaign in DIR,
// mismatched or incomplete parts); 1 internal.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/case_file.h"
#include "app/cli/command.h"
#include "app/montecarlo.h"
#include "app/parallel_for.h"
#include "lib/format_number.h"

namespace lvlin::cli {
namespace {

struct MonteCarloCommandOptions {
  std::string case_file, out, shard = "1/1";
  int jobs = 0;
  std::optional<long long> seed, samples, sample;
  bool no_plots = false, strict = false;
};

void Report(const std::string& what, const std::string& out, const MonteCarloSummary& s) {
  for (const std::string& w : s.warnings) std::cerr << "lvlin: warning: " << w << "\n";
  std::cout << what << ": wrote " << out << ": " << Counted(s.computed, "sample") << " computed, " << s.resumed
            << " already done, " << FormatNumber(s.seconds, 3) << " s; ";
  if (s.complete) std::cout << Counted(s.failures, "failing sample") << " (summary.md)\n";
  else std::cout << "campaign incomplete: rerun to resume, or merge the shards\n";
}

int RunMonteCarloCommand(const MonteCarloCommandOptions& opt) {
  CheckJobsOption(opt.jobs);
  if (opt.seed && *opt.seed < 0) throw InputError({"", std::nullopt, "--seed"}, "must be non-negative, got " + std::to_string(*opt.seed));
  MonteCarloOptions o;
  o.shard = ParseShard(opt.shard);
  const CaseFile c = LoadCaseFile(opt.case_file);
  o.jobs = opt.jobs;
  o.plots = !opt.no_plots;
  if (opt.seed) o.seed = static_cast<std::uint64_t>(*opt.seed);
  if (opt.samples) o.samples = *opt.samples;
  if (opt.sample) o.only_sample = *opt.sample;
  const MonteCarloSummary s = RunMonteCarlo(c, o, opt.out);
  Report("lvlin montecarlo", opt.out, s);
  return opt.strict && s.complete && s.failures > 0 ? kExitVerdictFailed : 0;
}

struct MergeOptions {
  std::vector<std::string> parts;
  std::string out;
  bool no_plots = false, strict = false;
};

int RunMerge(const MergeOptions& opt) {
  std::vector<std::filesystem::path> parts(opt.parts.begin(), opt.parts.end());
  const MonteCarloSummary s = MergeCampaigns(parts, opt.out, !opt.no_plots);
  Report("lvlin merge", opt.out, s);
  return opt.strict && s.failures > 0 ? kExitVerdictFailed : 0;
}

const bool registered_montecarlo = RegisterCommand([](CLI::App& app) -> Handler {
  auto opts = std::make_shared<MonteCarloCommandOptions>();
  auto* sub = app.add_subcommand("montecarlo",
                                 "Monte Carlo campaign of the case's [montecarlo] section: every sample dispersed, "
                                 "analysed as lvlin run does, tables and statistics into DIR (resumable)");
  sub->add_option("case", opts->case_file, "Case file (TOML) with a [montecarlo] section")->required();
  sub->add_option("--out", opts->out, "Campaign folder (written as samples finish; rerun to resume)")->required();
  sub->add_option("--jobs", opts->jobs, "Cores: samples computed at a time, one on each (0: every core)");
  sub->add_option("--seed", opts->seed, "Seed (overrides [montecarlo] seed)");
  sub->add_option("--samples", opts->samples, "Sample count (overrides [montecarlo] samples)");
  sub->add_option("--shard", opts->shard, "Compute share K of N (samples i with i mod N = K-1) for a job array");
  sub->add_option("--sample", opts->sample, "Rerun sample I only and write its dispersed case as sample_I.toml");
  sub->add_flag("--no-plots", opts->no_plots, "Write no plots");
  sub->add_flag("--strict", opts->strict, "Exit 3 when any sample fails");
  return {sub, [opts] { return RunMonteCarloCommand(*opts); }};
});

const bool registered_merge = RegisterCommand([](CLI::App& app) -> Handler {
  auto opts = std::make_shared<MergeOptions>();
  auto* sub = app.add_subcommand("merge", "Join the shard folders of one Monte Carlo campaign into DIR, exactly as "
                                          "a single run writes it");
  sub->add_option("parts", opts->parts, "Shard folders (lvlin montecarlo --shard K/N)")->required();
  sub->add_option("--out", opts->out, "Output folder (written atomically)")->required();
  sub->add_flag("--no-plots", opts->no_plots, "Write no plots");
  sub->add_flag("--strict", opts->strict, "Exit 3 when any sample fails");
  return {sub, [opts] { return RunMerge(*opts); }};
});

}  // namespace
}  // namespace lvlin::cli
