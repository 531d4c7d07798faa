#pragma once
// Bode data of a large model from its eigendecomposition, checked against the
// exact response
//
// With A = V diag(lambda) W, W V = I (analysis/eigen_decomposition.h),
//
//     G(s) = D + sum_k r_k / (s - lambda_k),   r_k = (C v_k)(w_k^T B)   (p x m),
//
// so once the residues are formed a frequency costs O(n) per pair instead of
// a refined solve of (s I - A) (analysis/frequency_response.h). The modal
// form is the exact response of a model whose eigenvalues and vectors carry
// the decomposition's round-off: where an eigenvalue is ill conditioned
// (nearly defective A: a launcher's rigid-body, nozzle and actuator poles) it
// can be off by percents, so it is used only where it is shown to match the
// exact response:
//
//   1. Check frequencies, on the grid: the grid point nearest to the damped
//      frequency of every eigenvalue with Im lambda > 0 inside the grid (the
//      mode's own error, |d lambda_k| / |s - lambda_k| relative, is largest
//      there and falls away from it), `checks_per_decade` points a decade
//      spread over the grid, and its two ends.
//   2. The exact response at every check frequency (one factorisation of
//      s I - A for every input there); a check passes when every pair is
//      within `max_relative_error` of it relative to |G_exact|.
//   3. A grid point strictly between two consecutive passing checks takes the
//      modal value; a check point takes its exact value; every other point
//      (beside a failed check, or a modal value that is not finite: s at an
//      eigenvalue) is solved exactly.
//
// The result is reported in ModalBodeSummary (how many checks, how many
// failed, the largest difference at a passing check, how many points were
// modal), so a report can say how its numbers were obtained. Below
// `min_states` states, for a defective A (no left eigenvectors), or with
// `max_relative_error` = 0, every point is exact (ComputeBodes).

#include <string>
#include <vector>

#include "analysis/eigen_decomposition.h"
#include "analysis/frequency_response.h"
#include "lib/linear_model.h"

namespace lvlin {

struct ModalBodeOptions {
  /// The modal form from this many states on (below it the exact solve is
  /// cheap enough); 0: never.
  int min_states = 200;
  /// A check passes when |G_modal - G_exact| <= max_relative_error |G_exact|
  /// for every pair. The exact paths are accurate to about 1e-9 of |G|
  /// (frequency_response.h); 0 makes every point exact.
  double max_relative_error = 1e-9;
  /// Log-spaced check frequencies a decade, besides those of the modes.
  int checks_per_decade = 8;

  /// "" or the first bad field (lib/option_check.h): min_states >= 0,
  /// max_relative_error in [0, 1e-3], checks_per_decade >= 1.
  std::string Validate() const;
};

struct ModalBodeSummary {
  bool modal = false;        ///< the modal form was tried (size, decomposition)
  int checks = 0;            ///< check frequencies solved exactly
  int failed_checks = 0;     ///< of them, where the modal form was off
  double max_checked_error = 0.0;  ///< largest relative difference at a passing check
  long modal_points = 0;     ///< grid points given the modal value
  long exact_points = 0;     ///< grid points solved exactly (checks included)
};

/// The responses of `pairs` (empty: every pair, input-major, as ComputeBodes)
/// on freq_hz, modal where checked (header) and exact elsewhere; the exact
/// solves use `exact` (method, refinement, threads; the modal sums run on
/// exact.threads too). `eig` must be the decomposition of model.A
/// (std::invalid_argument otherwise, CheckEigenDecompositionOf). Throws
/// std::invalid_argument "ComputeModalBodes: <Validate()>" for bad options,
/// PoleError as ComputeBodes for a pole on the axis at a grid frequency and
/// std::out_of_range for a bad index. `summary`, if given, says how the
/// numbers were obtained.
std::vector<BodeCurve> ComputeModalBodes(const LinearModel& model, const std::vector<IoPair>& pairs,
                                         const std::vector<double>& freq_hz, const EigenDecomposition& eig,
                                         const FrequencyResponseOptions& exact = {},
                                         const ModalBodeOptions& options = {},
                                         ModalBodeSummary* summary = nullptr);

}  // namespace lvlin
