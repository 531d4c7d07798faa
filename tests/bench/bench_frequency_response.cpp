// Frequency response of a 1000-state launcher-sized model at 2000 frequencies.
//
// Model: 450 lightly damped 2x2 modal blocks (0.5 to 500 Hz, zeta 0.001 to
// 0.02; 900 states) plus 100 "rigid body, nozzle, actuator and controller"
// states whose rows and columns couple densely to everything (as a flexible
// launcher's rigid/actuator states do through the mode shapes), seen through
// a random dense similarity transform so that nothing is block structured.
// 2 inputs, 3 outputs.
//
// Compares, per frequency, lvlin's balanced-Hessenberg evaluation (O(n^2),
// with and without iterative refinement) against a dense complex LU of
// (j w I - A) (O(n^3)) on a subset of the frequencies, and prints the ratio
// and the largest relative difference between the two.
//
// Run: build/tests/bench_frequency_response  (Release build)

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>

#include "analysis/frequency_response.h"

namespace {

using cd = std::complex<double>;
constexpr int kStates = 1000;
constexpr int kModes = 450;
constexpr int kFrequencies = 2000;
constexpr int kDenseSubset = 20;

const lvlin::LinearModel& BenchModel() {
  static const lvlin::LinearModel model = [] {
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    lvlin::LinearModel m;
    const int n = kStates, nr = kStates - 2 * kModes;
    m.A = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < kModes; ++k) {
      const double f = 0.5 * std::pow(1000.0, static_cast<double>(k) / (kModes - 1));
      const double w = 2 * std::numbers::pi * f;
      const double zeta = 0.001 * std::pow(20.0, 0.5 * (1 + u(rng)));
      const int i = 2 * k;
      m.A(i, i) = m.A(i + 1, i + 1) = -zeta * w;
      m.A(i, i + 1) = w * std::sqrt(1 - zeta * zeta);
      m.A(i + 1, i) = -m.A(i, i + 1);
    }
    for (int r = 2 * kModes; r < n; ++r) {
      m.A(r, r) = -(1.0 + 50.0 * (r - 2 * kModes) / nr);
      for (int c = 0; c < n; ++c) {
        if (c == r) continue;
        m.A(r, c) += 0.05 * u(rng);
        m.A(c, r) += 0.05 * u(rng);
      }
    }
    m.B = Eigen::MatrixXd::NullaryExpr(n, 2, [&] { return u(rng); });
    m.C = Eigen::MatrixXd::NullaryExpr(3, n, [&] { return u(rng); });
    m.D = Eigen::MatrixXd::Zero(3, 2);
    Eigen::MatrixXd t = Eigen::MatrixXd::Identity(n, n) +
                        Eigen::MatrixXd::NullaryExpr(n, n, [&] { return 0.3 * u(rng) / std::sqrt(n); });
    const Eigen::MatrixXd ti = t.inverse();
    m.A = t * m.A * ti;
    m.B = t * m.B;
    m.C = m.C * ti;
    return m;
  }();
  return model;
}

const std::vector<double>& Omegas() {
  static const std::vector<double> w = [] {
    std::vector<double> f = lvlin::LogGridHz(0.1, 1000.0, kFrequencies);
    for (double& x : f) x *= 2 * std::numbers::pi;
    return f;
  }();
  return w;
}

Eigen::MatrixXcd DenseResponse(const lvlin::LinearModel& m, double w) {
  Eigen::MatrixXcd a = -m.A.cast<cd>();
  a.diagonal().array() += cd(0, w);
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(a);
  return m.C.cast<cd>() * lu.solve(m.B.cast<cd>()) + m.D.cast<cd>();
}

void BM_EvaluatorSetup(benchmark::State& state) {
  const lvlin::LinearModel& m = BenchModel();
  for (auto _ : state) {
    lvlin::FrequencyResponseEvaluator e(m);
    benchmark::DoNotOptimize(e);
  }
}

// One full sweep of all 2000 frequencies, all 3 x 2 pairs; time per frequency
// is reported as the inverse of the "freq/s" counter.
void BM_HessenbergSweep(benchmark::State& state) {
  const lvlin::LinearModel& m = BenchModel();
  const lvlin::FrequencyResponseEvaluator e(
      m, {.balance = true, .iterative_refinement = state.range(0) != 0});
  for (auto _ : state) {
    for (double w : Omegas()) benchmark::DoNotOptimize(e.Evaluate(w));
  }
  state.counters["freq/s"] =
      benchmark::Counter(static_cast<double>(kFrequencies), benchmark::Counter::kIsIterationInvariantRate);
}

// Dense complex LU on every 100th frequency (20 of the 2000).
void BM_DenseLuSubset(benchmark::State& state) {
  const lvlin::LinearModel& m = BenchModel();
  for (auto _ : state) {
    for (int i = 0; i < kDenseSubset; ++i) {
      benchmark::DoNotOptimize(DenseResponse(m, Omegas()[i * (kFrequencies / kDenseSubset)]));
    }
  }
  state.counters["freq/s"] =
      benchmark::Counter(static_cast<double>(kDenseSubset), benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_EvaluatorSetup)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_HessenbergSweep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_DenseLuSubset)->Unit(benchmark::kMillisecond)->Iterations(1);

// Records each run's seconds per frequency so main() can print the ratio.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const auto it = r.counters.find("freq/s");
      if (it != r.counters.end() && it->second.value > 0) {
        per_freq_s[r.benchmark_name()] = 1.0 / it->second.value;
      }
    }
  }
  std::map<std::string, double> per_freq_s;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const lvlin::LinearModel& m = BenchModel();
  std::printf("model: %d states, %d inputs, %d outputs; %d frequencies 0.1..1000 Hz\n",
              m.num_states(), m.num_inputs(), m.num_outputs(), kFrequencies);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  // Agreement between the two methods on the dense subset.
  const lvlin::FrequencyResponseEvaluator e(m);
  double worst = 0;
  for (int i = 0; i < kDenseSubset; ++i) {
    const double w = Omegas()[i * (kFrequencies / kDenseSubset)];
    const Eigen::MatrixXcd a = e.Evaluate(w), b = DenseResponse(m, w);
    worst = std::max(worst, (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff());
  }
  std::printf("largest relative difference Hessenberg vs dense LU (subset): %.2e\n", worst);
  const auto get = [&](const std::string& name) {
    const auto it = reporter.per_freq_s.find(name);
    return it == reporter.per_freq_s.end() ? 0.0 : it->second;
  };
  const double dense = get("BM_DenseLuSubset/iterations:1");
  for (const char* name : {"BM_HessenbergSweep/0/iterations:1", "BM_HessenbergSweep/1/iterations:1"}) {
    const double h = get(name);
    if (h > 0 && dense > 0) {
      std::printf("%s: %.3f ms per frequency, dense LU %.3f ms: ratio %.1fx; full sweep %.2f s\n",
                  name, 1e3 * h, 1e3 * dense, dense / h, h * kFrequencies);
    }
  }
  benchmark::Shutdown();
  return 0;
}
