// Trim and linearisation of the lift-off case, and `lvlin run` end to end.
//
//   BM_PlantEvaluation   one Evaluate() of the launcher plant
//   BM_Trim              Levenberg-Marquardt trim at the case's flight time
//   BM_Linearize         one linearisation of the main request (TVC closed,
//                        GNC open; default options, so every core), model
//                        evaluations reported as a counter
//   BM_Linearize50Modes  the same with 50 synthetic bending modes per plane
//                        (232 states; tests/bench/synthetic_modes.h), dense
//                        central differences on threads:1 and threads:2
//                        (LinearizeOptions::threads), wall-clock time; the
//                        1- over 2-thread ratio of this run is printed last
//                        (each instance first checks that its model is the
//                        serial one bit for bit)
//   BM_RunCase           the whole run: trim, main model, one model per loop,
//                        eigen table, Bode pairs, margins (no files)
//   BM_RunCommand        `lvlin run cases/liftoff.toml --out DIR --no-plots`
//                        as a process, end to end (files written)
//
// Run (Release build): build/tests/bench_linearize [--benchmark_filter=...]
// (--benchmark_filter=Linearize50 --benchmark_repetitions=5: the ratio of the
// medians).

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/case_file.h"
#include "app/run_case.h"
#include "linearize/linearize.h"
#include "linearize/trim.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "tests/bench/synthetic_modes.h"

namespace {

const std::string kCase = std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml";

const lvlin::CaseFile& File() {
  static const lvlin::CaseFile c = lvlin::LoadCaseFile(kCase);
  return c;
}
const lvlin::VehicleCase& Case() { return File().vehicle; }

void BM_PlantEvaluation(benchmark::State& state) {
  const lvlin::LaunchVehiclePlant plant(Case());
  const Eigen::VectorXd x = plant.InitialState();
  lvlin::SignalValues v;
  Eigen::VectorXd xdot(plant.num_states());
  for (auto _ : state) {
    plant.Evaluate(0.0, x, nullptr, &v, &xdot);
    benchmark::DoNotOptimize(xdot.data());
  }
}
BENCHMARK(BM_PlantEvaluation);

void BM_Trim(benchmark::State& state) {
  const lvlin::LaunchVehiclePlant plant(Case());
  long evals = 0;
  for (auto _ : state) {
    const lvlin::TrimResult r =
        lvlin::Trim(plant, File().analysis.flight_time, plant.InitialState(), lvlin::LauncherTrimProblem(plant));
    evals = r.evaluations;
    benchmark::DoNotOptimize(r.trimmed_residual_norm);
  }
  state.counters["model_evaluations"] = static_cast<double>(evals);
}
BENCHMARK(BM_Trim)->Unit(benchmark::kMillisecond);

void BM_Linearize(benchmark::State& state) {
  const lvlin::LaunchVehiclePlant plant(Case());
  const lvlin::TrimResult tr =
      lvlin::Trim(plant, File().analysis.flight_time, plant.InitialState(), lvlin::LauncherTrimProblem(plant));
  const lvlin::LinearizationRequest req = lvlin::MainRequest(Case(), File().analysis);
  long evals = 0;
  int n = 0, m = 0, p = 0;
  for (auto _ : state) {
    const lvlin::TaylorApproximation ta = lvlin::FirstOrderTaylorApproximation(plant, tr.point, req);
    evals = ta.evaluations;
    n = ta.model.num_states();
    m = ta.model.num_inputs();
    p = ta.model.num_outputs();
    benchmark::DoNotOptimize(ta.model.A.data());
  }
  state.counters["model_evaluations"] = static_cast<double>(evals);
  state.counters["n"] = n;
  state.counters["m"] = m;
  state.counters["p"] = p;
}
BENCHMARK(BM_Linearize)->Unit(benchmark::kMillisecond);

// The lift-off vehicle with 50 synthetic modes per plane, trimmed, and its
// main request linearised serially (the reference of every thread count).
struct FiftyModes {
  lvlin::VehicleCase vehicle;
  std::unique_ptr<lvlin::LaunchVehiclePlant> plant;
  lvlin::TrimResult trim;
  lvlin::LinearizationRequest request;
  lvlin::TaylorApproximation serial;
};

const FiftyModes& Fifty() {
  static const FiftyModes f = [] {
    FiftyModes r;
    r.vehicle = Case();
    r.vehicle.modes = std::make_shared<const lvlin::ModalData>(
        lvlin::bench::SyntheticModes(50, lvlin::bench::PlantStations(r.vehicle)));
    r.plant = std::make_unique<lvlin::LaunchVehiclePlant>(r.vehicle);
    r.trim = lvlin::Trim(*r.plant, File().analysis.flight_time, r.plant->InitialState(),
                         lvlin::LauncherTrimProblem(*r.plant));
    r.request = lvlin::MainRequest(r.vehicle, File().analysis);
    lvlin::LinearizeOptions o;
    o.threads = 1;
    r.serial = lvlin::FirstOrderTaylorApproximation(*r.plant, r.trim.point, r.request, o);
    return r;
  }();
  return f;
}

bool SameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

void BM_Linearize50Modes(benchmark::State& state) {
  const FiftyModes& f = Fifty();
  lvlin::LinearizeOptions o;
  o.threads = static_cast<int>(state.range(0));
  const lvlin::TaylorApproximation check = lvlin::FirstOrderTaylorApproximation(*f.plant, f.trim.point, f.request, o);
  if (!SameBits(check.model.A, f.serial.model.A) || !SameBits(check.model.B, f.serial.model.B) ||
      !SameBits(check.model.C, f.serial.model.C) || !SameBits(check.model.D, f.serial.model.D) ||
      check.evaluations != f.serial.evaluations) {
    state.SkipWithError("the model differs from the serial one");
    return;
  }
  for (auto _ : state) {
    const lvlin::TaylorApproximation ta = lvlin::FirstOrderTaylorApproximation(*f.plant, f.trim.point, f.request, o);
    benchmark::DoNotOptimize(ta.model.A.data());
  }
  state.counters["model_evaluations"] = static_cast<double>(f.serial.evaluations);
  state.counters["n"] = f.serial.model.num_states();
  state.counters["m"] = f.serial.model.num_inputs();
  state.counters["p"] = f.serial.model.num_outputs();
}
BENCHMARK(BM_Linearize50Modes)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RunCase(benchmark::State& state) {
  long evals = 0;
  for (auto _ : state) {
    const lvlin::RunCaseResult r = lvlin::RunCase(Case(), File().analysis);
    evals = r.model_evaluations;
    benchmark::DoNotOptimize(r.main.model.A.data());
  }
  state.counters["model_evaluations"] = static_cast<double>(evals);
}
BENCHMARK(BM_RunCase)->Unit(benchmark::kMillisecond);

void BM_RunCommand(benchmark::State& state) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "lvlin_bench_run";
  const std::string cmd = std::string(LVLIN_EXE) + " run " + kCase + " --out " + out.string() +
                          " --no-plots > /dev/null";
  for (auto _ : state) {
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("lvlin run failed");
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_RunCommand)->Unit(benchmark::kMillisecond)->Iterations(3);

// The console's report, keeping BM_Linearize50Modes' wall-clock time per
// thread count: the median of the repetitions if there are several, else the
// one run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  // In colour on a terminal, counters as name=value (the default reporter's look).
  RatioReporter() : ConsoleReporter(isatty(fileno(stdout)) ? OO_Color : OO_None) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const std::string name = r.run_name.function_name;
      if (name != "BM_Linearize50Modes" || r.error_occurred) continue;
      const bool single = r.run_type == Run::RT_Iteration && r.repetitions <= 1;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (!single && !median) continue;
      const int threads = std::atoi(r.run_name.args.substr(r.run_name.args.find(':') + 1).c_str());
      ms_[threads] = {r.GetAdjustedRealTime(), r.GetAdjustedCPUTime()};
    }
  }
  // Wall-clock times and their ratio; the CPU time is the calling thread's
  // alone (Google Benchmark's measure), the share of the work it did.
  void PrintRatio() const {
    if (!ms_.count(1) || !ms_.count(2)) return;
    const Time one = ms_.at(1), two = ms_.at(2);
    std::printf("BM_Linearize50Modes: 1 thread %.1f ms (CPU %.1f ms), 2 threads %.1f ms (calling thread's CPU %.1f ms), "
                "speed-up %.2fx\n",
                one.wall, one.cpu, two.wall, two.cpu, one.wall / two.wall);
  }

 private:
  struct Time {
    double wall, cpu;
  };
  std::map<int, Time> ms_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  reporter.PrintRatio();
  return 0;
}
