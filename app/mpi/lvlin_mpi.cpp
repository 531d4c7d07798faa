// `lvlin-mpi montecarlo CASE.toml --out DIR [--seed S] [--samples N] [--no-plots] [--strict]`:
// the Monte Carlo campaign of `lvlin montecarlo` on an MPI cluster, e.g.
//   mpirun -n 64 lvlin-mpi montecarlo cases/liftoff.toml --out /shared/mc
//
// Rank 0 plans the campaign (app/montecarlo.h: checks, folder, resume) and
// deals the samples out one at a time to whichever rank asks, computing
// samples itself on a second thread meanwhile; every rank writes its samples
// into DIR (a folder all ranks see), and rank 0 writes the tables at the end.
// Each sample draws from its own streams, so the output is byte for byte the
// one `lvlin montecarlo` writes on one machine. Exit status as lvlin's.
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include "app/case_file.h"
#include "app/montecarlo.h"
#include "lib/errors.h"
#include "lib/format_number.h"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LVLIN_LEAK_SANITIZER 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) && !defined(LVLIN_LEAK_SANITIZER)
#define LVLIN_LEAK_SANITIZER 1
#endif
#ifdef LVLIN_LEAK_SANITIZER
#include <sanitizer/lsan_interface.h>
#endif

namespace {

constexpr int kTagReady = 1, kTagWork = 2;

// Leak checks in a sanitized build (.ci/sanitize). OpenMPI 4.1 (Debian 12)
// loses a few small blocks while it runs (PMIx key lookups, the argv copies
// and strings of its components) and leaves more at MPI_Finalize in
// components it unloads, where LeakSanitizer's exit-time check could only
// name "<unknown module>". So lvlin-mpi checks before MPI_Finalize, while
// the components are loaded, and suppresses blocks allocated inside
// OpenMPI's libraries, or by strdup and vasprintf from a component unloaded
// during MPI_Init (lvlin calls neither). Every other lost block is reported;
// the exit-time check is then off. Blocks MPI_Init allocates on the main
// thread are not checked (a component unloaded during MPI_Init leaves no
// name for a suppression). The suppressions are this program's alone: the
// rest of the suite runs with .ci/lsan.supp.
#ifdef LVLIN_LEAK_SANITIZER
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libpmix.so\n"
         "leak:libopen-pal.so\n"
         "leak:libopen-rte.so\n"
         "leak:libmpi.so\n"
         "leak:/openmpi/\n"
         "leak:__vasprintf_internal\n"
         "leak:strdup\n";
}
#endif

void CheckLeaksBeforeFinalize() {
#ifdef LVLIN_LEAK_SANITIZER
  __lsan_do_leak_check();
#endif
}

struct Options {
  std::string case_file, out;
  std::optional<long long> seed, samples;
  bool no_plots = false, strict = false;
};

// Rank 0's dispatcher: answers each "ready" with the next sample (-1: no
// more), polling every millisecond so it leaves the cores to the samples.
void DealSamples(const lvlin::CampaignPlan& plan, std::atomic<std::size_t>& next, int workers) {
  int active = workers;
  while (active > 0) {
    int ready = 0;
    MPI_Request request;
    MPI_Status status;
    MPI_Irecv(&ready, 1, MPI_INT, MPI_ANY_SOURCE, kTagReady, MPI_COMM_WORLD, &request);
    for (int done = 0; !done;) {
      MPI_Test(&request, &done, &status);
      if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const std::size_t k = next++;
    long long sample = k < plan.todo.size() ? plan.todo[k] : -1;
    MPI_Send(&sample, 1, MPI_LONG_LONG, status.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
    if (sample < 0) --active;
  }
}

void WorkSamples(const lvlin::CampaignPlan& plan) {
  for (;;) {
    int ready = 1;
    long long sample = -1;
    MPI_Send(&ready, 1, MPI_INT, 0, kTagReady, MPI_COMM_WORLD);
    MPI_Recv(&sample, 1, MPI_LONG_LONG, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (sample < 0) return;
    lvlin::ComputeAndStoreSample(plan, sample);
  }
}

// Rank 0 plans first (and reports bad input); the others then open the
// prepared folder. Returns the exit status every rank ends with.
int Run(const Options& opt, int rank, int size) {
  int status = 0;
  std::string message;
  std::optional<lvlin::CaseFile> c;
  std::optional<lvlin::CampaignPlan> plan;
  lvlin::MonteCarloOptions mo;
  mo.run.threads = 1;  // one rank per core: each sample's sweeps and scans serially
  mo.plots = !opt.no_plots;
  if (opt.seed) mo.seed = static_cast<std::uint64_t>(*opt.seed);
  if (opt.samples) mo.samples = *opt.samples;
  auto prepare = [&] {
    try {
      if (opt.seed && *opt.seed < 0)
        throw lvlin::InputError({"", std::nullopt, "--seed"}, "must be non-negative, got " + std::to_string(*opt.seed));
      c.emplace(lvlin::LoadCaseFile(opt.case_file));
      plan.emplace(lvlin::PlanCampaign(*c, mo, opt.out));
    } catch (const lvlin::InputError& e) {
      status = lvlin::kExitBadInput;
      message = std::string("lvlin-mpi: error: ") + e.what();
    } catch (const std::exception& e) {
      status = lvlin::kExitInternalError;
      message = std::string("lvlin-mpi: internal error: ") + e.what();
    }
  };
  if (rank == 0) prepare();
  MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (status == 0 && rank != 0) prepare();
  int worst = status;
  MPI_Allreduce(&status, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (worst != 0) {
    if (!message.empty() && (rank == 0 || status != 0)) std::cerr << message << "\n";
    return worst;
  }
  if (rank != 0) {
    WorkSamples(*plan);
    MPI_Barrier(MPI_COMM_WORLD);
    return 0;
  }
  std::atomic<std::size_t> next{0};
  std::thread own([&] {
    for (std::size_t k = next++; k < plan->todo.size(); k = next++) lvlin::ComputeAndStoreSample(*plan, plan->todo[k]);
  });
  DealSamples(*plan, next, size - 1);
  own.join();
  MPI_Barrier(MPI_COMM_WORLD);
  const lvlin::MonteCarloSummary s = lvlin::FinishCampaign(*plan);
  for (const std::string& w : s.warnings) std::cerr << "lvlin-mpi: warning: " << w << "\n";
  std::cout << "lvlin-mpi montecarlo: wrote " << opt.out << " on " << lvlin::Counted(size, "rank") << ": "
            << lvlin::Counted(s.computed, "sample") << " computed, " << s.resumed << " already done, "
            << lvlin::FormatNumber(s.seconds, 3) << " s; " << lvlin::Counted(s.failures, "failing sample")
            << " (summary.md)\n";
  return opt.strict && s.failures > 0 ? lvlin::kExitVerdictFailed : 0;
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
#ifdef LVLIN_LEAK_SANITIZER
  // What MPI_Init allocates on this thread is OpenMPI's, some of it in
  // components it unloads again before the check below can name them.
  __lsan_disable();
#endif
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
#ifdef LVLIN_LEAK_SANITIZER
  __lsan_enable();
#endif
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  CLI::App app{"lvlin-mpi: Monte Carlo campaigns of lvlin on MPI ranks"};
  app.require_subcommand(1);
  Options opt;
  auto* sub = app.add_subcommand("montecarlo", "lvlin montecarlo, its samples dealt out to the MPI ranks");
  sub->add_option("case", opt.case_file, "Case file (TOML) with a [montecarlo] section")->required();
  sub->add_option("--out", opt.out, "Campaign folder, seen by every rank")->required();
  sub->add_option("--seed", opt.seed, "Seed (overrides [montecarlo] seed)");
  sub->add_option("--samples", opt.samples, "Sample count (overrides [montecarlo] samples)");
  sub->add_flag("--no-plots", opt.no_plots, "Write no plots");
  sub->add_flag("--strict", opt.strict, "Exit 3 when any sample fails");
  int rc = 0;
  try {
    app.parse(argc, argv);
    rc = Run(opt, rank, size);
  } catch (const CLI::ParseError& e) {
    rc = rank == 0 ? (app.exit(e) == 0 ? 0 : lvlin::kExitBadInput) : lvlin::kExitBadInput;
  }
  CheckLeaksBeforeFinalize();
  MPI_Finalize();
  return rc;
}
