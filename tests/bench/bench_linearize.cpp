// Trim and linearisation of the lift-off case, and `lvlin run` end to end.
//
//   BM_PlantEvaluation   one Evaluate() of the launcher plant
//   BM_Trim              Levenberg-Marquardt trim at the case's flight time
//   BM_Linearize         one linearisation of the main request (TVC closed,
//                        GNC open), model evaluations reported as a counter
//   BM_RunCase           the whole run: trim, main model, one model per loop,
//                        eigen table, Bode pairs, margins (no files)
//   BM_RunCommand        `lvlin run cases/liftoff.toml --out DIR --no-plots`
//                        as a process, end to end (files written)
//
// Run (Release build): build/tests/bench_linearize [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "app/case_file.h"
#include "app/run_case.h"
#include "linearize/linearize.h"
#include "linearize/trim.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"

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

}  // namespace

BENCHMARK_MAIN();
