// Frequency-response accuracy on the shipped cases against a 50-digit
// reference (tests/utilities/fifty_digit_response.h) of the very matrices
// lvlin linearised.
//
// The claim tested (analysis/frequency_response.h, "Accuracy"): every path
// gives every entry of G to 1e-9 of max(|G|, 1e-9 T), T the size of the
// terms that cancel in it (T / |G| is the entry's componentwise condition
// number). The floor matters only for couplings that are zero in the
// physics and round-off in the matrices (the heavy-lift case's wind inputs
// at zero airspeed, whose B columns are linearisation noise of 3e-10, reach
// the body at 1e-29); the pairs each case plots are held to 1e-9 of |G|
// alone, the cross-coupling pairs whose output is a small difference of
// large terms (a piston's force from the other piston's command) included.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "analysis/frequency_response.h"
#include "app/case_file.h"
#include "app/run_case.h"
#include "lib/errors.h"
#include "lib/format_number.h"
#include "models/case_loader.h"
#include "tests/utilities/fifty_digit_response.h"

namespace lvlin {
namespace {

using Reference = testing::FiftyDigitResponse;
using testing::FiftyDigitResponseAt;

constexpr double kAccuracy = 1e-9;
// Entries whose condition T / |G| exceeds 1e9 are held to 1e-18 T instead.
constexpr double kMaxCondition = 1e9;

struct Sweep {
  std::vector<double> hz;
  std::vector<Reference> ref;
};

Sweep ReferenceSweep(const LinearModel& model, const std::vector<double>& hz) {
  Sweep s{hz, {}};
  for (double f : hz) s.ref.push_back(FiftyDigitResponseAt(model, 2 * std::numbers::pi * f));
  return s;
}

// Every output of every input on every frequency of `sweep` through
// `method`: the worst error relative to max(|G|, T / kMaxCondition), T the
// reference's terms (tests/utilities/fifty_digit_response.h).
struct Accuracy {
  double worst = 0;
  std::string where;
};

// `plotted` (input, output) pairs, if any, are held to |G| alone.
Accuracy Measure(const LinearModel& model, FrequencyResponseMethod method, const Sweep& sweep,
                 const std::vector<IoPair>& plotted = {}) {
  FrequencyResponseOptions o;
  o.method = method;
  o.threads = 1;
  const FrequencyResponseEvaluator eval(model, o);
  EXPECT_EQ(eval.method(), method);
  Accuracy acc;
  for (size_t k = 0; k < sweep.hz.size(); ++k) {
    const Eigen::MatrixXcd g = eval.Evaluate(2 * std::numbers::pi * sweep.hz[k]);
    const Reference& ref = sweep.ref[k];
    for (int r = 0; r < g.rows(); ++r) {
      for (int j = 0; j < g.cols(); ++j) {
        const bool pair_only = !plotted.empty();
        if (pair_only && std::none_of(plotted.begin(), plotted.end(),
                                      [&](const IoPair& q) { return q.input == j && q.output == r; }))
          continue;
        const double err = std::abs(g(r, j) - ref.g(r, j));
        const double floor = pair_only ? 0.0 : ref.terms(r, j) / kMaxCondition;
        const double scale = std::max(std::abs(ref.g(r, j)), floor);
        const double rel = err == 0 ? 0 : err / scale;
        if (rel > acc.worst) {
          acc.worst = rel;
          acc.where = model.input_names[j] + " -> " + model.output_names[r] + " at " +
                      FormatNumber(sweep.hz[k], 6) + " Hz";
        }
      }
    }
  }
  return acc;
}

// The worst error, `what` naming the case for the failure message.
double WorstError(const LinearModel& model, FrequencyResponseMethod method, const Sweep& sweep,
                  const std::string& what, const std::vector<IoPair>& plotted = {}) {
  const Accuracy a = Measure(model, method, sweep, plotted);
  EXPECT_LE(a.worst, kAccuracy) << what << " " << ToString(method) << ": " << a.where;
  return a.worst;
}

int IndexOf(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  return static_cast<int>(it - names.begin());
}

RunCaseResult Linearised(const CaseFile& c) {
  RunCaseOptions options;
  options.plots = false;
  options.disk_margins = false;
  options.simultaneous_disk_margins = false;
  // Max q's reference flight (20 s to 47.5 s) at a 2 ms RK4 step: any
  // operating point serves a test of the solves, and the flight was most of
  // this test's time under the sanitizers.
  options.simulation_step = 2e-3;
  return RunCase(c.vehicle, c.analysis, options);
}

CaseFile Shipped(const std::string& file) {
  return LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/" + file);
}

// Every 20th frequency of the case's own Bode grid and its last one.
std::vector<double> CaseGrid(const AnalysisRequest& a) {
  const std::vector<double> grid = LogGridHz(a.freq_min_hz, a.freq_max_hz, a.freq_points);
  std::vector<double> hz;
  for (size_t i = 0; i < grid.size(); i += 20) hz.push_back(grid[i]);
  hz.push_back(grid.back());
  return hz;
}

class ShippedCase : public ::testing::TestWithParam<const char*> {};

// The dense (Hessenberg) path is what kAuto gives these models, the sparse
// path is forced, the bordered path refuses them (no bordered structure at
// 28 to 83 states). All inputs and outputs of the main model on every 20th
// frequency of the case's grid; the case's plotted pairs (conditions T / |G|
// up to 1.5e3, 6.5e4 and 6.2e11) held to their own |G| alone. Worst errors
// today, dense and sparse, all entries: lift-off 2.3e-14, 2.6e-15; max q
// 9.7e-14, 9.7e-14; heavy lift 2.8e-11, 4.3e-11; plotted pairs 4e-17 to
// 1.2e-11. Before the extended-precision refinement the Hessenberg path was
// off by 3.4e-5 on lift-off's piston1.cmd -> piston2.force at 1 kHz and by
// 2.4e-2 on heavy lift's core.piston1.cmd -> core.piston2.force at 0.7 Hz.
TEST_P(ShippedCase, EveryPathMatchesTheFiftyDigitReference) {
  const CaseFile c = Shipped(GetParam());
  const RunCaseResult r = Linearised(c);
  const LinearModel& model = r.main.model;
  const Sweep sweep = ReferenceSweep(model, CaseGrid(c.analysis));
  std::vector<IoPair> plotted;
  double condition = 0;  // the largest of a plotted pair
  for (const BodePair& pair : c.analysis.bode) {
    plotted.push_back({IndexOf(model.input_names, pair.input), IndexOf(model.output_names, pair.output)});
    for (const Reference& ref : sweep.ref)
      condition = std::max(condition, ref.terms(plotted.back().output, plotted.back().input) /
                                          std::abs(ref.g(plotted.back().output, plotted.back().input)));
  }
  EXPECT_GT(condition, 1e3);  // hard cases: the cross-coupling pairs
  EXPECT_EQ(FrequencyResponseEvaluator(model).method(), FrequencyResponseMethod::kHessenberg);
  for (FrequencyResponseMethod method : {FrequencyResponseMethod::kHessenberg, FrequencyResponseMethod::kSparse}) {
    WorstError(model, method, sweep, GetParam());
    WorstError(model, method, sweep, GetParam(), plotted);
  }
  FrequencyResponseOptions bordered;
  bordered.method = FrequencyResponseMethod::kBordered;
  EXPECT_THROW(FrequencyResponseEvaluator(model, bordered), InputError);
}

INSTANTIATE_TEST_SUITE_P(Cases, ShippedCase, ::testing::Values("liftoff.toml", "maxq.toml", "heavy_lift.toml"),
                         [](const auto& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

// Without the refinement the same Hessenberg path misses the claim on the
// heavy-lift case's plotted cross-coupling pair: the test above can fail.
TEST(FrequencyResponseAccuracy, WithoutRefinementTheCrossCouplingPairIsOff) {
  const CaseFile c = Shipped("heavy_lift.toml");
  const RunCaseResult r = Linearised(c);
  const LinearModel& model = r.main.model;
  const int j = IndexOf(model.input_names, "core.piston1.cmd"), i = IndexOf(model.output_names, "core.piston2.force");
  const double hz = 0.697106;  // where the force crosses a near-zero
  const Reference ref = FiftyDigitResponseAt(model, 2 * std::numbers::pi * hz);
  FrequencyResponseOptions plain;
  plain.iterative_refinement = false;
  const auto rel = [&](const FrequencyResponseOptions& o) {
    const std::complex<double> g = FrequencyResponseEvaluator(model, o).Evaluate({.input = j, .output = i}, 2 * std::numbers::pi * hz);
    return std::abs(g - ref.g(i, j)) / std::abs(ref.g(i, j));
  };
  EXPECT_GT(rel(plain), 1e-4);
  EXPECT_LT(rel({}), kAccuracy);
}

}  // namespace
}  // namespace lvlin
