#pragma once
// Disk margins of loops broken at input/output pairs of a LinearModel
//
//     L(s) = sign * G(s)(outputs, inputs)   (k x k; k = 1 for one loop),
//     closed by unity negative feedback, S = (I + L)^{-1}, T = I - S,
//
// as in analysis/margins.h (sign = -1 at a loop opening of the linearised
// launcher, whose own closure is u = +y).
//
// Each loop's gain is perturbed by the disk-shaped multiplicative factor
//
//     f(delta) = (1 + delta (1 - sigma)/2) / (1 - delta (1 + sigma)/2),   |delta| < alpha
//
// (Seiler, Packard and Gahinet, "An introduction to disk margins", IEEE
// Control Systems Magazine 40(5), 2020, docs/references.md). The skew sigma
// chooses the disk: 0 the balanced one, symmetric in dB; +1 the S-based one
// (alpha = min_w |1 + L|, the classical stability margin); -1 the T-based one.
// The closed loop stays stable for every such factor, one per loop, if and
// only if (small gain theorem)
//
//     alpha < alpha_max = 1 / sup_w mu(S(jw) + (sigma - 1)/2 I),
//
// mu the structured singular value for diagonal complex perturbations; for
// one loop mu is the magnitude, |S + (sigma - 1)/2|.
//
// From alpha (a = (1 - sigma)/2, b = (1 + sigma)/2, a + b = 1), the disk's
// real-axis intercepts are the disk-based gain margins and its intersection
// with the unit circle the disk-based phase margin:
//
//     gamma_min = max(0, (1 - alpha a) / (1 + alpha b))         lower (dB <= 0)
//     gamma_max = (1 + alpha a) / (1 - alpha b), inf if alpha b >= 1   upper (dB >= 0)
//     DPM = 2 asin(min(1, alpha / sqrt(4 + alpha^2 (1 - sigma^2))))   (deg)
//
// For sigma = 0: gamma = [(1 - alpha/2)/(1 + alpha/2), (1 + alpha/2)/(1 - alpha/2)],
// DPM = 2 atan(alpha/2). A disk margin is a margin against simultaneous gain
// AND phase change, so it never exceeds the classical margins: gamma_min is
// at least the largest classical gain-reduction factor, gamma_max at most
// the smallest gain-increase factor, DPM at most the smallest |PM|.
//
// Method
//   1. Nominal closed loop: eigenvalues of A_cl (CloseLoops, analysis/margins.h);
//      poles slower than search.slow_pole_limit_rad_s set apart as in the
//      margins. An unstable closed loop has no disk margin (status
//      kClosedLoopUnstable, alpha = 0).
//   2. The grid of the classical margins (MakeMarginSearchGrid: log base
//      grid plus points_per_mode points across every lightly damped
//      eigenvalue), densified around the open- AND closed-loop eigenvalues
//      (the sensitivity peaks at the lightly damped closed-loop poles), plus
//      w = 0 when no slow pole is set apart and L(0) is finite. Then adaptive
//      bisection in ln w wherever the peak function changes by more than
//      search.max_gain_step_db between neighbours (breadth-first, budget
//      search.max_refinement_evaluations).
//   3. Every local maximum of the sampled function within a factor
//      `refine_fraction` of the largest is refined by Brent's minimiser
//      (golden section with parabolic steps; Brent 1973, "Algorithms for
//      minimization without derivatives", ch. 5) in u = ln w between its
//      grid neighbours, to `rel_tol_freq` relative in w.
//   4. Multi-loop: at each frequency an upper bound of mu by D-scaling,
//      mu(M) <= min over positive diagonal D of sigma_max(D M D^-1)
//      (DiagonalMuUpperBound below), so the simultaneous alpha reported is a
//      guaranteed (conservative) one. The bound equals mu for up to three
//      loops (Doyle 1982, "Analysis of feedback systems with structured
//      uncertainties", IEE Proc. D 129(6)); `bound_is_exact` says so. The
//      loop-at-a-time margins, each loop perturbed with the others closed,
//      come from the diagonal entries of the same S (the loop's own
//      sensitivity with the other loops closed) on the same grid.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analysis/margins.h"
#include "lib/linear_model.h"

namespace lvlin {

struct DiskMarginOptions {
  /// sigma: 0 balanced (symmetric gain margins in dB), +1 S-based, -1
  /// T-based. Skews beyond +-1 (disks favouring one gain direction more
  /// than S or T do) are refused.
  double skew = 0.0;
  /// Range, base grid, mode densification, bisection thresholds and budget,
  /// slow-pole limit, response method: the same search as the classical
  /// margins of the loop.
  MarginOptions search;
  /// Brent tolerance of a peak, relative, on its frequency. The peak VALUE
  /// converges quadratically, to about eps + tol^2.
  double rel_tol_freq = 1e-9;
  /// Local maxima of the grid refined: those above this fraction of the
  /// largest sampled value (0 < f <= 1). A lower one is not the peak unless
  /// the grid misses the shape of the function by more than that factor.
  double refine_fraction = 0.5;
  /// D-scaling: Nelder-Mead restarts and evaluations per restart, and the
  /// relative decrease below which a restart counts as converged.
  int dscaling_max_restarts = 8;
  int dscaling_max_evaluations = 4000;
  double dscaling_rel_tol = 1e-12;
  /// ComputeLoopDiskMargin: the nominal closed loop's classified poles when
  /// the caller has them (LoopMargins::closed_loop_classification of the same
  /// model, loop and sign), so A_cl is decomposed once for both searches;
  /// null: computed here. Their sum and the sum of their squares must be
  /// trace(A_cl) and trace(A_cl^2) to round-off (std::invalid_argument
  /// otherwise). The open loop's come from
  /// search.open_loop_eigen when it is given.
  std::shared_ptr<const PoleClassification> closed_loop;

  /// "" if valid, else the first problem, exactly one of
  ///   "skew must be finite, got <v>"   "skew must be in [-1, 1], got <v>"
  ///   "rel_tol_freq must be in (0, 0.1], got <v>"
  ///   "refine_fraction must be in (0, 1], got <v>"
  ///   "dscaling_max_restarts must be >= 1, got <v>"
  ///   "dscaling_max_evaluations must be >= 10, got <v>"
  ///   "dscaling_rel_tol must be in (0, 1e-3], got <v>"
  std::string Validate() const;
};

/// The disk-based margins of one disk size alpha at skew sigma (header formulas).
struct DiskMargin {
  double alpha = 0.0;                 ///< disk size; 0: no margin (closed loop unstable)
  double peak = 0.0;                  ///< sup_w |S + (sigma - 1)/2| (or its mu bound) = 1/alpha
  double freq_hz = 0.0;               ///< where the peak binds
  double gain_margin_lower_db = 0.0;  ///< 20 log10 gamma_min <= 0 (-inf: down to zero gain)
  double gain_margin_upper_db = 0.0;  ///< 20 log10 gamma_max >= 0 (+inf: any increase)
  double phase_margin_deg = 0.0;      ///< in [0, 180]
};

/// gamma_min, gamma_max (as dB) and DPM of alpha at `skew` (peak and freq_hz
/// left 0). Throws std::invalid_argument unless alpha >= 0 and |skew| <= 1.
DiskMargin DiskMarginFromAlpha(double alpha, double skew);

enum class DiskMarginStatus {
  kComputed,            ///< the nominal closed loop is stable; margins are from the peak
  kClosedLoopUnstable,  ///< no disk margin: alpha = 0, gain margins 0 dB, phase margin 0
};

/// "computed" or "closed loop unstable".
std::string ToString(DiskMarginStatus status);

struct LoopDiskMargin {
  std::string input, output;  ///< signal names of the pair
  double skew = 0.0;
  DiskMarginStatus status = DiskMarginStatus::kComputed;
  DiskMargin margin;
  /// The peak sits at an end of the searched band (the margin may be smaller
  /// outside it); `note` says which.
  bool peak_at_band_end = false;
  int closed_loop_unstable_poles = 0;  ///< clearly right of the axis (analysis/pole_classification.h), slow poles set apart
  std::string note;
  long evaluations = 0;  ///< evaluations of L(jw)
};

/// Disk margin of the single loop L = sign * G(output, input) (0-based
/// indices). Throws std::invalid_argument naming the option if
/// options.Validate() fails, std::out_of_range for a bad index, and
/// InputError if sign is not +1 or -1 or the loop is not well posed
/// (1 + L(inf) = 0), with the margins' messages.
LoopDiskMargin ComputeLoopDiskMargin(const LinearModel& model, int input, int output, double sign = +1.0,
                                     const DiskMarginOptions& options = {});

struct MultiLoopDiskMargin {
  std::vector<std::string> inputs, outputs;  ///< the k loops' signal names, paired
  double skew = 0.0;
  DiskMarginStatus status = DiskMarginStatus::kComputed;
  /// All k loops perturbed at once, independently: alpha = 1 / sup_w of the
  /// D-scaled mu upper bound (guaranteed; equal to mu for k <= 3).
  DiskMargin simultaneous;
  bool bound_is_exact = false;  ///< k <= 3
  bool peak_at_band_end = false;
  /// Loop-at-a-time (loop i perturbed, the others closed), in input order.
  std::vector<DiskMargin> loop_at_a_time;
  int closed_loop_unstable_poles = 0;  ///< every loop closed, slow poles set apart
  std::string note;
  long evaluations = 0;  ///< evaluations of G(jw) (k x k each)
};

/// Simultaneous and loop-at-a-time disk margins of the k loops (inputs[i],
/// outputs[i]) of `model`, L = sign * G(outputs, inputs). Throws
/// std::invalid_argument for an invalid option, lists of different lengths,
/// a repeated index or no loop; std::out_of_range for a bad index; InputError
/// if closing the loops is not well posed (CloseLoops) or sign is not +-1.
MultiLoopDiskMargin ComputeMultiLoopDiskMargin(const LinearModel& model, const std::vector<int>& inputs,
                                               const std::vector<int>& outputs, double sign = +1.0,
                                               const DiskMarginOptions& options = {});

/// Upper bound of the structured singular value of a square complex M for
/// diagonal complex scalar perturbations Delta = diag(delta_1 .. delta_k):
///
///   mu(M) = 1 / min{ max|delta_i| : det(I - M Delta) = 0 }
///         <= min over d > 0 of sigma_max(D M D^-1),  D = diag(d),
///
/// with max_i |M_ii| <= mu(M). log sigma_max(e^X M e^-X) is convex in the
/// diagonal X (Sezginer and Overton, "The largest singular value of
/// e^X A e^-X is convex on convex sets of commuting matrices", IEEE TAC
/// 35(2), 1990), so the minimum is global: started from Osborne's balancing
/// of |M| (equal off-diagonal row and column 2-norms), it is found by Brent's
/// one-dimensional minimiser for k = 2 and by restarted Nelder-Mead
/// (Nelder and Mead 1965) in ln d for k >= 3 (the function is not smooth
/// where the largest singular value is repeated, which is typical at the
/// minimum, so no gradient method). d_1 = 1.
struct MuBound {
  double upper = 0.0;  ///< sigma_max(D M D^-1) at the returned d
  double lower = 0.0;  ///< max_i |M_ii|
  Eigen::VectorXd d;   ///< the scaling, d(0) = 1
  long evaluations = 0;  ///< singular-value evaluations
};
MuBound DiagonalMuUpperBound(const Eigen::MatrixXcd& m, const DiskMarginOptions& options = {});

}  // namespace lvlin
