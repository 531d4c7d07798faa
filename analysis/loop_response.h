#pragma once
// One loop's transfer function L(s) = sign G_{output,input}(s), as the
// margin, disk-margin and CSI searches evaluate it (margins.h,
// disk_margins.h, csi.h).
//
// A search evaluates L at thousands of frequencies to place its brackets and
// peaks, and reads its results at a few dozen. A loop therefore has two forms:
//   - exact: FrequencyResponseEvaluator (frequency_response.h), the method's
//     solve with its mixed-precision refinement. Every number a search
//     reports is read from it.
//   - scan: a cheaper form that only places brackets and peaks, used where
//     it agrees with the exact response to LoopScanOptions::max_relative_error
//     at check frequencies (four a decade from a tenth of the smallest
//     nonzero |lambda| to a thousand times the largest, and the damped
//     frequency of the lightly damped modes, zeta < 0.05, up to 40). Where
//     every check passes the form is used at every frequency; otherwise in
//     the band spanned by the longest run of passing checks, and the exact
//     response outside it. (A frozen launcher's loop is such a case: far
//     below the slow trajectory poles and far above the roll-off, where |L|
//     is 1e-12, a double-precision solve of any form is off by percents,
//     which is why the exact response is refined.) The forms:
//       * modal, for large models (n >= modal_min_states) whose
//         eigendecomposition is at hand: sign (d + sum_k r_k / (s - lambda_k)),
//         r_k = (c V)_k (V^-1 b)_k, O(n) per frequency;
//       * triangular, below that size: the real Schur form T = U^T A_b U of
//         the balanced A (A_b = S^-1 A S, S a power-of-two diagonal),
//         L = sign (d + c_t (s I - T)^-1 b_t) with b_t = U^T S^-1 b and
//         c_t = c S U, by back substitution on the quasi-triangular T: n^2/2
//         real-by-complex products per frequency and no factorisation. U is
//         orthogonal, so the form is as well conditioned as A itself, where
//         the modal form of a nearly defective A (a launcher's rigid-body,
//         nozzle and actuator poles) is off by percents;
//       * exact, when neither passes its check (or both are switched off).
// A search that brackets on the scan form re-brackets every root on the
// exact form before its final Brent iterations, and reads each peak's value
// from the exact form at the frequency the scan found (margins.h,
// disk_margins.h, csi.h).

#include <atomic>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analysis/frequency_response.h"
#include "lib/linear_model.h"

namespace lvlin {

struct EigenDecomposition;

/// The single-input single-output model of the loop (input, output) of
/// `model`, 0-based: A, that input's column of B, that output's row of C,
/// their entry of D, the two names. Throws std::out_of_range for an index
/// outside the model.
LinearModel LoopModel(const LinearModel& model, int input, int output);

enum class LoopScanForm { kExact, kTriangular, kModal };

struct LoopScanOptions {
  /// The modal form from this many states on, when an eigendecomposition is
  /// given; 0: never.
  int modal_min_states = 200;
  /// The triangular form below modal_min_states (or at any size when no
  /// eigendecomposition is given and the model is below it).
  bool triangular = true;
  /// A scan form is used only if it matches the exact response to this
  /// relative error at every check frequency.
  double max_relative_error = 1e-6;
  /// Threads for the check evaluations (lib/parallel_for.h).
  int threads = 1;

  /// "" if valid, else the first problem, e.g.
  /// "max_relative_error must be in [0, 1], got 2".
  std::string Validate() const;
};

class LoopResponse {
 public:
  /// The loop of (input, output) of `model`, 0-based; exact scan form until
  /// ChooseScanForm. Throws std::out_of_range for an index outside the model.
  LoopResponse(const LinearModel& model, int input, int output, double sign, FrequencyResponseOptions response = {});

  /// Picks the scan form (header). `eig` is the decomposition of the model's
  /// A or null. std::invalid_argument "LoopResponse::ChooseScanForm: ..."
  /// for options out of range.
  void ChooseScanForm(const EigenDecomposition* eig, const LoopScanOptions& options);

  /// Exact L(j w) and L(s); PoleError (lib/errors.h) at a pole.
  std::complex<double> L(double w_rad_s) const { return LAt({0.0, w_rad_s}); }
  std::complex<double> LAt(std::complex<double> s) const;
  /// The scan form's L(j w) and L(s); PoleError at a pole of the form.
  std::complex<double> Scan(double w_rad_s) const { return ScanAt({0.0, w_rad_s}); }
  std::complex<double> ScanAt(std::complex<double> s) const;
  /// The same four with no value at a pole: for the searches, which step
  /// over a pole on the axis and go on.
  std::optional<std::complex<double>> TryL(double w_rad_s) const { return TryLAt({0.0, w_rad_s}); }
  std::optional<std::complex<double>> TryLAt(std::complex<double> s) const;
  std::optional<std::complex<double>> TryScan(double w_rad_s) const { return TryScanAt({0.0, w_rad_s}); }
  std::optional<std::complex<double>> TryScanAt(std::complex<double> s) const;

  LoopScanForm scan_form() const { return form_; }
  /// Largest relative difference scan/exact at the check frequencies inside
  /// the band (0 for the exact form).
  double scan_error() const { return scan_error_; }
  /// Where the scan form is used, |s| in [band_lo, band_hi] (rad/s); the
  /// exact response elsewhere. [0, inf] when every check passed.
  double band_lo_rad_s() const { return band_lo_; }
  double band_hi_rad_s() const { return band_hi_; }
  /// Evaluations so far, exact and scan.
  long evaluations() const { return exact_count_.load() + scan_count_.load(); }
  long exact_evaluations() const { return exact_count_.load(); }

  /// The single-input single-output model of the loop (A, b, c, d).
  const LinearModel& siso() const { return siso_; }

 private:
  std::optional<std::complex<double>> ModalAt(std::complex<double> s) const;
  std::optional<std::complex<double>> TriangularAt(std::complex<double> s) const;
  // Checks the current form at check_w (ascending) and sets the band; false
  // when no band of two or more passing checks exists.
  bool Trust(const std::vector<double>& check_w, const LoopScanOptions& options);

  LinearModel siso_;
  double sign_;
  FrequencyResponseEvaluator exact_;
  LoopScanForm form_ = LoopScanForm::kExact;
  double scan_error_ = 0.0;
  double band_lo_ = 0.0, band_hi_ = std::numeric_limits<double>::infinity();
  // Modal form.
  Eigen::VectorXcd lambda_, residues_;
  // Triangular form: T (quasi-upper-triangular), b_t, c_t.
  Eigen::MatrixXd t_;
  Eigen::VectorXd bt_, ct_;
  mutable std::atomic<long> exact_count_{0}, scan_count_{0};
};

}  // namespace lvlin
