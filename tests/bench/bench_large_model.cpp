// Frequency response and margins of a 1000-state flexible-launcher-like model.
//
// Model (tests/analysis/large_models.h): 480 lightly damped bending modes
// (0.2 to 500 Hz, zeta 0.001 to 0.02, the lowest mode at 0.001) in
// generalised coordinates, bordered by 40 dense "rigid body, nozzle, actuator
// and controller" rows and columns: 1000 states, nnz(A) ~ 8% of n^2;
// 2 inputs, 3 outputs; 2000 frequencies from 0.05 to 1000 Hz.
//
// Measured in this one run and printed as a table:
//   bordered Schur complement of the border (analysis/bordered_shifted_solve.h),
//            structure found once from the pattern (all 2000 frequencies)
//   sparse   KLU per frequency, symbolic analysis reused (all 2000 frequencies)
//   dense    balanced Hessenberg, O(n^2) per frequency (every 10th frequency)
//   LU       dense complex LU of (j w I - A), O(n^3) (every 100th frequency)
// with the ratios, the largest relative disagreement with the dense LU (on
// its subset and right at the damped frequencies of the 8 lightest-damped
// modes below 2 Hz), the memory of each path, and the margins of two loops
// through the model (every crossing) with the modal scan and without, on
// the bordered and on the sparse exact response.
//
// Run: build/tests/bench_large_model [--no-margins]
// (Release build; ~1 minute without the margins, ~8 minutes with them, on 2 cores)

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <numbers>
#include <vector>

#include <Eigen/Eigenvalues>

#include "analysis/bordered_shifted_solve.h"
#include "analysis/frequency_response.h"
#include "analysis/margins.h"
#include "analysis/sparse_shifted_lu.h"
#include "tests/analysis/large_models.h"

namespace {

using cd = std::complex<double>;
using Clock = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;
constexpr int kFrequencies = 2000;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double MaxRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

double RelDiff(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

}  // namespace

int main(int argc, char** argv) {
  const bool margins = !(argc > 1 && std::string(argv[1]) == "--no-margins");
  lvlin::testing::BorderedModalSpec spec;
  spec.num_modes = 480;
  spec.num_border = 40;
  spec.f_min_hz = 0.2;
  spec.f_max_hz = 500.0;
  const lvlin::testing::BorderedModal bm = lvlin::testing::MakeBorderedModal(spec);
  const lvlin::SparseStateSpace& sm = bm.model;
  const int n = static_cast<int>(sm.A.rows());
  std::vector<double> omegas = lvlin::LogGridHz(0.05, 1000.0, kFrequencies);
  for (double& w : omegas) w *= 2 * kPi;
  std::printf("model: %d states (%d modes, %d border states), %d inputs, %d outputs, nnz(A) = %ld "
              "(%.1f%% of n^2); %d frequencies 0.05..1000 Hz\n",
              n, spec.num_modes, spec.num_border, static_cast<int>(sm.B.cols()),
              static_cast<int>(sm.C.rows()), static_cast<long>(sm.A.nonZeros()),
              100.0 * sm.A.nonZeros() / (double(n) * n), kFrequencies);
  const double rss_start = MaxRssMb();

  // --- Sparse paths first, before any n x n array exists in the process ---
  auto t0 = Clock::now();
  const lvlin::FrequencyResponseEvaluator bordered(sm);  // kAuto
  auto t1 = Clock::now();
  std::vector<Eigen::MatrixXcd> g_bordered(omegas.size());
  for (size_t i = 0; i < omegas.size(); ++i) g_bordered[i] = bordered.Evaluate(omegas[i]);
  auto t2 = Clock::now();
  const double rss_bordered = MaxRssMb();
  const double bordered_setup = Seconds(t0, t1), bordered_per = Seconds(t1, t2) / omegas.size();
  if (bordered.method() != lvlin::FrequencyResponseMethod::kBordered) {
    std::printf("kAuto did not choose the bordered path (%s)\n",
                std::string(lvlin::ToString(bordered.method())).c_str());
    return 1;
  }
  const lvlin::ShiftedBorderedSchur& schur = *bordered.bordered_schur();
  std::printf("bordered structure: %d border states, %zu blocks of at most %d states\n",
              schur.border_size(), schur.structure().blocks.size(),
              schur.structure().max_block_size());
  const lvlin::FrequencyResponseEvaluator bordered_plain(
      sm, {.iterative_refinement = false, .method = lvlin::FrequencyResponseMethod::kBordered});
  t0 = Clock::now();
  for (size_t i = 0; i < omegas.size(); i += 2) Eigen::MatrixXcd g = bordered_plain.Evaluate(omegas[i]);
  t1 = Clock::now();
  const double bordered_plain_per = Seconds(t0, t1) / ((omegas.size() + 1) / 2);

  t0 = Clock::now();
  const lvlin::FrequencyResponseEvaluator sparse(sm, {.method = lvlin::FrequencyResponseMethod::kSparse});
  t1 = Clock::now();
  std::vector<Eigen::MatrixXcd> g_sparse(omegas.size());
  for (size_t i = 0; i < omegas.size(); ++i) g_sparse[i] = sparse.Evaluate(omegas[i]);
  t2 = Clock::now();
  const double rss_sparse = MaxRssMb();
  const double sparse_setup = Seconds(t0, t1), sparse_per = Seconds(t1, t2) / omegas.size();
  const lvlin::ShiftedSparseLu::Factor f = sparse.sparse_lu()->FactorAt(cd(0, omegas[1000]));

  // --- Dense paths ---------------------------------------------------------
  const lvlin::LinearModel dm = lvlin::testing::ToDense(sm);
  t0 = Clock::now();
  const lvlin::FrequencyResponseEvaluator hess(dm, {.method = lvlin::FrequencyResponseMethod::kHessenberg});
  t1 = Clock::now();
  const lvlin::FrequencyResponseEvaluator hess_plain(
      dm, {.iterative_refinement = false, .method = lvlin::FrequencyResponseMethod::kHessenberg});
  std::vector<size_t> hess_idx, lu_idx;
  for (size_t i = 0; i < omegas.size(); i += 10) hess_idx.push_back(i);
  for (size_t i = 0; i < omegas.size(); i += 100) lu_idx.push_back(i);
  auto t3 = Clock::now();
  std::vector<Eigen::MatrixXcd> g_hess(omegas.size());
  for (size_t i : hess_idx) g_hess[i] = hess.Evaluate(omegas[i]);
  auto t4 = Clock::now();
  for (size_t i : hess_idx) Eigen::MatrixXcd g = hess_plain.Evaluate(omegas[i]);
  auto t5 = Clock::now();
  std::vector<Eigen::MatrixXcd> g_lu(omegas.size());
  for (size_t i : lu_idx) g_lu[i] = lvlin::testing::DenseLuResponse(dm, cd(0, omegas[i]), false);
  auto t6 = Clock::now();
  const double hess_setup = Seconds(t0, t1);
  const double hess_per = Seconds(t3, t4) / hess_idx.size();
  const double hess_plain_per = Seconds(t4, t5) / hess_idx.size();
  const double lu_per = Seconds(t5, t6) / lu_idx.size();

  // --- Accuracy --------------------------------------------------------------
  double sparse_vs_lu = 0, hess_vs_lu = 0, bordered_vs_lu = 0;
  for (size_t i : lu_idx) {
    const Eigen::MatrixXcd ref = lvlin::testing::DenseLuResponse(dm, cd(0, omegas[i]));
    sparse_vs_lu = std::max(sparse_vs_lu, RelDiff(g_sparse[i], ref));
    hess_vs_lu = std::max(hess_vs_lu, RelDiff(g_hess[i], ref));
    bordered_vs_lu = std::max(bordered_vs_lu, RelDiff(g_bordered[i], ref));
  }
  double sparse_vs_hess = 0, bordered_vs_hess = 0;
  for (size_t i : hess_idx) {
    sparse_vs_hess = std::max(sparse_vs_hess, RelDiff(g_sparse[i], g_hess[i]));
    bordered_vs_hess = std::max(bordered_vs_hess, RelDiff(g_bordered[i], g_hess[i]));
  }
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(dm.A, false).eigenvalues();
  std::vector<std::pair<double, double>> light;  // (zeta, w_d) below 2 Hz
  for (const cd& l : eig) {
    if (l.imag() > 0 && l.imag() < 2 * kPi * 2.0) light.push_back({-l.real() / std::abs(l), l.imag()});
  }
  std::sort(light.begin(), light.end());
  light.resize(std::min<size_t>(light.size(), 8));
  double res_sparse = 0, res_hess = 0, res_plain = 0, res_bordered = 0, res_bordered_plain = 0,
         zeta_lo = 1;
  for (const auto& [zeta, w] : light) {
    const Eigen::MatrixXcd ref = lvlin::testing::DenseLuResponse(dm, cd(0, w));
    res_bordered = std::max(res_bordered, RelDiff(bordered.Evaluate(w), ref));
    res_bordered_plain = std::max(res_bordered_plain, RelDiff(bordered_plain.Evaluate(w), ref));
    res_sparse = std::max(res_sparse, RelDiff(sparse.Evaluate(w), ref));
    res_hess = std::max(res_hess, RelDiff(hess.Evaluate(w), ref));
    res_plain = std::max(res_plain, RelDiff(hess_plain.Evaluate(w), ref));
    zeta_lo = std::min(zeta_lo, zeta);
  }

  std::printf("\n| path | setup | per frequency | vs dense LU | 2000 frequencies |\n");
  std::printf("|---|---|---|---|---|\n");
  std::printf("| bordered Schur (refined)    | %7.1f ms | %8.3f ms | %6.0fx | %7.2f s |\n",
              1e3 * bordered_setup, 1e3 * bordered_per, lu_per / bordered_per,
              bordered_per * kFrequencies);
  std::printf("| bordered Schur (plain)      |            | %8.3f ms | %6.0fx | %7.2f s |\n",
              1e3 * bordered_plain_per, lu_per / bordered_plain_per, bordered_plain_per * kFrequencies);
  std::printf("| sparse KLU (refined)        | %7.1f ms | %8.3f ms | %6.0fx | %7.2f s |\n",
              1e3 * sparse_setup, 1e3 * sparse_per, lu_per / sparse_per, sparse_per * kFrequencies);
  std::printf("| dense Hessenberg (refined)  | %7.1f ms | %8.3f ms | %6.0fx | %7.2f s |\n",
              1e3 * hess_setup, 1e3 * hess_per, lu_per / hess_per, hess_per * kFrequencies);
  std::printf("| dense Hessenberg (plain)    |            | %8.3f ms | %6.0fx | %7.2f s |\n",
              1e3 * hess_plain_per, lu_per / hess_plain_per, hess_plain_per * kFrequencies);
  std::printf("| dense complex LU            |            | %8.3f ms |      1x | %7.2f s |\n",
              1e3 * lu_per, lu_per * kFrequencies);
  std::printf("\nlargest relative difference against the dense LU (refined):\n");
  std::printf("  on the LU subset (%zu frequencies):   bordered %.1e, sparse %.1e, Hessenberg "
              "%.1e; vs Hessenberg on %zu frequencies: bordered %.1e, sparse %.1e\n",
              lu_idx.size(), bordered_vs_lu, sparse_vs_lu, hess_vs_lu, hess_idx.size(),
              bordered_vs_hess, sparse_vs_hess);
  std::printf("  at the %zu lightest-damped resonances below 2 Hz (zeta down to %.4f): bordered "
              "refined %.1e, bordered plain %.1e, sparse %.1e, Hessenberg refined %.1e, "
              "Hessenberg plain %.1e\n",
              light.size(), zeta_lo, res_bordered, res_bordered_plain, res_sparse, res_hess,
              res_plain);
  std::printf("\nmemory: bordered evaluator %.2f MB (border %d x %d dense rows and columns) + "
              "%.2f MB scratch per evaluation; sparse evaluator %.2f MB (nnz(A) %ld, nnz(L+U) "
              "%ld), dense evaluator %.2f MB; process peak RSS %.1f MB at start, %.1f MB after the "
              "bordered sweep, %.1f MB after the sparse sweep, %.1f MB at the end\n",
              bordered.memory_bytes() / 1e6, schur.border_size(), n, schur.factor_bytes() / 1e6,
              sparse.memory_bytes() / 1e6, static_cast<long>(sm.A.nonZeros()), f.lu_nonzeros(),
              hess.memory_bytes() / 1e6, rss_start, rss_bordered, rss_sparse, MaxRssMb());

  // --- Margins of loops through the model ----------------------------------
  if (!margins) return 0;
  std::printf("\n");
  for (const auto& [input, output] : {std::pair{0, 0}, std::pair{1, 2}}) {
    for (int modal_min : {200, 0}) {
      for (const auto method :
           {lvlin::FrequencyResponseMethod::kBordered, lvlin::FrequencyResponseMethod::kSparse}) {
        lvlin::MarginOptions opt;
        opt.modal_scan_min_states = modal_min;
        opt.frequency_response_method = method;
        auto m0 = Clock::now();
        const lvlin::LoopMargins lm = lvlin::ComputeLoopMargins(dm, input, output, +1.0, opt);
        auto m1 = Clock::now();
        std::printf("margins u%d -> y%d (%s, %s response): %zu gain crossovers, %zu phase "
                    "crossovers, %.1f s\n",
                    input + 1, output + 1, modal_min ? "modal scan, exact refinement" : "exact scan",
                    std::string(lvlin::ToString(method)).c_str(), lm.gain_crossovers.size(),
                    lm.phase_crossovers.size(), Seconds(m0, m1));
      }
    }
  }
  return 0;
}
