#pragma once
// Stability margins of a loop broken at one input/output pair of a LinearModel
//
//     L(s) = sign * G(s)(output, input)      under unity NEGATIVE feedback:
//     u_input = r - sign * y_output,  closed loop 1 + L(s) = 0.
//
// sign = +1 when the model is the plant as seen by a controller that will
// subtract it (the textbook case); sign = -1 when the plant's own closure is
// u = +y, as at a GNC loop opening of a linearised launcher (the opened
// signal is added back, not subtracted).
//
// Reported, for every crossing (all of them, not only the first):
//   gain crossover  |L(j w_c)| = 1:
//       phase_margin_deg = 180 + arg L(j w_c), wrapped into (-180, 180]
//       delay_margin_s   = (phase margin taken in [0, 360)) * pi/180 / w_c
//                          (the smallest added delay e^{-s tau} that puts the
//                          loop through -1 at w_c)
//   phase crossover arg L(j w_p) = -180 + k 360, i.e. Im L = 0 with Re L < 0:
//       gain_margin_db = -20 log10 |L(j w_p)|  (positive: gain may rise by
//                        that much; negative: a gain REDUCTION by that much
//                        reaches -1, the low-frequency margin of an
//                        aerodynamically unstable launcher)
//       including w_p = 0 when L(0) is finite, real and negative and no slow
//       poles are set apart (with them L(0) lies inside the slow cluster).
//
// Method
//   1. Grid in w (rad/s): log-spaced `points_per_decade` from w_lo to w_hi,
//      w_lo = 1e-3 * (smallest nonzero |lambda| of A), w_hi = 1e3 * max(largest
//      |lambda|, ||A||_1, ||b|| ||c||) (beyond w_hi, |L - d| < 1e-3 ||b|| ||c|| / ||A||),
//      densified around every eigenvalue lambda =
//      -sigma + j w_d: `points_per_mode` points over w_d +- `mode_halfwidths`
//      * max(sigma, 1e-6 w_d), so a lightly damped bending peak is sampled
//      across its half-power band wherever it falls; then adaptively bisected
//      (in log w) wherever the phase moves more than `max_phase_step_deg` or
//      |L| changes by more than `max_gain_step_db` between neighbours. The
//      bisection is breadth-first with a total budget, and skips (and the
//      crossing search ignores) neighbours where |L| < `magnitude_floor`: a
//      loop of high relative degree reaches the round-off level of the solve
//      inside the range, where its phase is noise and depth-first bisection
//      would cost 2^depth evaluations per grid interval.
//      Steps 1, 2 and 5 run on the loop's scan form (analysis/loop_response.h:
//      modal for large models, MarginOptions::modal_scan_min_states, the
//      real Schur form below), once it is checked against the exact
//      response; every bracket is then re-bracketed on the exact response
//      before step 3 (tests/analysis/test_margins_at_size.cpp counts every
//      crossing of a 241-state flexible loop against a brute-force scan,
//      with and without).
//   2. Sign changes of the smooth functions log|L(jw)| (gain crossings) and
//      Im L / |L| = sin(arg L) (phase crossings; the wrapped phase is never
//      used for root finding) bracket the crossings.
//   3. Each bracket is refined by Brent's method (Brent 1973, "Algorithms
//      for minimization without derivatives", ch. 4) in u = ln w to a
//      relative frequency tolerance of `rel_tol_freq`. Brackets around a pole
//      of L on the imaginary axis (a sign change through infinity, not zero)
//      are rejected by checking the residual at the converged point.
//   4. Closed-loop verdict from the eigenvalues of
//          A_cl = A - sign * b (1 + sign d)^{-1} c
//      classified with the open loop's by analysis/pole_classification.h
//      (LAPACK dgeevx on the balanced matrix; a pole is unstable only when
//      its real part exceeds its round-off radius eps ||B||_1 / s_i times
//      100). Poles within round-off of the axis are counted apart: they are
//      in neither P nor Z, make the closed loop marginal (not stable), and
//      the Nyquist contour is indented round the open-loop ones.
//   5. Nyquist check: the number N of clockwise encirclements of -1 by L
//      along the Nyquist contour (the imaginary axis, indented to the right
//      around open-loop poles on it) is counted from the phase of 1 + L and
//      compared with Z - P, Z and P the closed- and open-loop eigenvalue
//      counts in the open right half plane. `nyquist_consistent` is false
//      (and `note` says why) if they disagree: the margins of an open-loop
//      unstable plant then need a closer look, e.g. a denser grid.
//
// Gain and phase crossovers exactly at a grid end are not searched beyond
// it; a loop whose |L| stays on one side of 1 has no gain crossover, reported
// as an empty list and explained in `note` ("infinite" margins).

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "analysis/eigen_decomposition.h"
#include "analysis/frequency_response.h"
#include "analysis/loop_response.h"
#include "analysis/pole_classification.h"
#include "lib/linear_model.h"

namespace lvlin {

struct MarginOptions {
  /// Base grid density. 100/decade resolves any crossing of a loop with
  /// damping above ~0.05 before densification.
  int points_per_decade = 100;
  /// 0: automatic (see above). Otherwise the search range in rad/s.
  double min_freq_rad_s = 0.0;
  double max_freq_rad_s = 0.0;
  /// Extra points per eigenvalue, over +- mode_halfwidths damping bandwidths.
  int points_per_mode = 41;
  double mode_halfwidths = 8.0;
  /// Adaptive bisection thresholds between neighbouring grid points.
  double max_phase_step_deg = 10.0;
  double max_gain_step_db = 3.0;
  int max_bisection_depth = 20;
  /// |L| below which the computed loop is taken as round-off (-240 dB): a
  /// pair of neighbours both below it is neither refined nor searched for
  /// crossings. A high-relative-degree loop (a GNC loop through a TVC loop
  /// and filters) falls to the round-off level of the solve, 1e-17 and less,
  /// well inside the automatic range; there its phase is random.
  double magnitude_floor = 1e-12;
  /// Midpoints the adaptive refinement may add in all (breadth-first, so
  /// the refinement is uniform when it runs out; the note then says so).
  long max_refinement_evaluations = 20000;
  /// Evaluations the Nyquist contour may use (the count fails beyond it).
  long max_nyquist_evaluations = 200000;
  /// Brent tolerance, relative, on the crossing frequency.
  double rel_tol_freq = 1e-10;
  /// Large models (n >= modal_scan_min_states; 0 disables): the grid, the
  /// adaptive bisection and the Nyquist count run on the modal form
  /// sign (d + sum_k r_k / (s - lambda_k)) from one eigen-decomposition
  /// (O(n) per frequency), used only if it matches the exact response to
  /// 1e-6 at check frequencies (lightly damped modes among them); each
  /// crossing is then re-bracketed and refined by Brent on the exact response.
  int modal_scan_min_states = 200;
  /// Below modal_scan_min_states, the same steps on the real Schur form of
  /// the balanced A (analysis/loop_response.h), n^2/2 products per
  /// frequency instead of a factorisation and a refined solve; checked and
  /// re-bracketed the same way. Off: the exact response throughout.
  bool triangular_scan = true;
  /// How the exact response is evaluated (analysis/frequency_response.h).
  FrequencyResponseMethod frequency_response_method = FrequencyResponseMethod::kAuto;
  /// Poles (open or closed loop) with |s| below this (rad/s) are slow
  /// trajectory dynamics, not attitude-loop stability: a launcher's frozen
  /// model keeps position, roll and the gravity-gradient (altitude) pole,
  /// sqrt(2 g / R) = 1.75e-3 rad/s, whose time constants exceed the flight
  /// phase. They are counted apart (open/closed_loop_slow_poles), left out
  /// of P, Z and the verdict, and the Nyquist contour is indented around the
  /// whole cluster |s| < limit at the origin. 0: no pole is slow.
  double slow_pole_limit_rad_s = 0.0;
  /// Threads for the grid, the adaptive bisection levels, the modal-form
  /// check and the Brent refinement of the brackets (lib/parallel_for.h):
  /// 0 every core, 1 serial. The results do not depend on it (each
  /// evaluation is independent and goes to its own slot); the Nyquist count
  /// is sequential. A caller that already runs on every core passes 1.
  int threads = 0;
  /// The eigendecomposition of the model's A when the caller has it (the
  /// eigen table's, analysis/eigen_decomposition.h), so that it is computed
  /// once per model; null: the margins compute what they need (eigenvalues
  /// only below modal_scan_min_states). Must be of the model's A
  /// (std::invalid_argument otherwise); ComputeLoopAtATimeMargins drops it
  /// where other loops are closed (a different A).
  std::shared_ptr<const EigenDecomposition> open_loop_eigen;

  /// "" when the options can be used, else the first field that cannot,
  /// e.g. "points_per_decade must be >= 1, got 0" (lib/option_check.h).
  /// The searches below throw std::invalid_argument with it.
  std::string Validate() const;
};

/// The scan-form choice of these options (analysis/loop_response.h), for
/// every search that scans a loop with them (margins, disk margins, CSI).
LoopScanOptions ScanOptionsOf(const MarginOptions& options);

struct GainCrossover {
  double freq_hz = 0.0;
  double phase_margin_deg = 0.0;  ///< 180 + arg L, in (-180, 180]
  double delay_margin_s = 0.0;    ///< phase margin in [0, 360) over w_c
};

struct PhaseCrossover {
  double freq_hz = 0.0;          ///< 0 for the static crossover L(0) < 0
  double gain_margin_db = 0.0;   ///< -20 log10 |L|
};

struct LoopMargins {
  std::string input, output;                     ///< signal names of the pair
  std::vector<GainCrossover> gain_crossovers;    ///< ascending frequency
  std::vector<PhaseCrossover> phase_crossovers;  ///< ascending frequency
  bool closed_loop_stable = false;
  int open_loop_unstable_poles = 0;    ///< P: clearly right of the axis (loop-at-a-time: other loops closed)
  int closed_loop_unstable_poles = 0;  ///< Z: clearly right of the axis, of A_cl (all loops closed)
  /// Within round-off of the imaginary axis (PoleSide::kNearAxis), not in
  /// P: indented around in the Nyquist count.
  int open_loop_imaginary_axis_poles = 0;
  /// Within round-off of the imaginary axis, not in Z: the closed loop is
  /// then marginal (closed_loop_stable is false).
  int closed_loop_imaginary_axis_poles = 0;
  int open_loop_slow_poles = 0;    ///< |s| < MarginOptions::slow_pole_limit_rad_s, not in P
  int closed_loop_slow_poles = 0;  ///< |s| < MarginOptions::slow_pole_limit_rad_s, not in Z
  int nyquist_encirclements = 0;       ///< N: clockwise encirclements of -1 by L
  bool nyquist_consistent = false;     ///< N == Z - P
  std::vector<std::complex<double>> closed_loop_poles;  ///< eigenvalues of A_cl
  /// The same poles classified (analysis/pole_classification.h), for a disk
  /// margin of the same loop (DiskMarginOptions::closed_loop), which then
  /// does not decompose A_cl again.
  std::shared_ptr<const PoleClassification> closed_loop_classification;
  std::string note;                    ///< plain-language remarks (infinite margins, ...)
  long evaluations = 0;                ///< evaluations of L(s) used (grid, refinement, Brent, Nyquist)
  long exact_evaluations = 0;          ///< of them, of the exact response (analysis/loop_response.h)
};

/// The frequencies step 1 of the method starts from, before the adaptive
/// bisection: the base log grid over [min_freq_rad_s, max_freq_rad_s]
/// (automatic from the eigenvalues `poles` of `a`, ||A||_1 and the loop's
/// input/output scale `bc` = ||b|| ||c|| when the options give 0), densified
/// around every eigenvalue with a positive imaginary part. Poles within
/// round-off of the origin (ClassifiedPole::near_origin) and slower than options.slow_pole_limit_rad_s do not set the range.
/// Shared by every search over a loop's frequency axis (analysis/disk_margins.h).
struct MarginSearchGrid {
  double min_freq_rad_s = 0.0, max_freq_rad_s = 0.0;
  std::vector<double> freq_rad_s;  ///< ascending, both ends included
};
/// Throws std::invalid_argument if the range is empty.
MarginSearchGrid MakeMarginSearchGrid(const Eigen::MatrixXd& a, const std::vector<ClassifiedPole>& poles,
                                      double bc, const MarginOptions& options);

/// Margins of L = sign * G(output, input) (0-based indices). Throws
/// std::out_of_range for a bad index and InputError if 1 + sign * d = 0 (the
/// closed loop is not well posed) or sign is not +1 or -1.
LoopMargins ComputeLoopMargins(const LinearModel& model, int input, int output, double sign = +1.0,
                               MarginOptions options = {});

/// Loop-at-a-time margins for paired channels (inputs[i], outputs[i]): for
/// each channel i the others are closed with u_j = r_j - sign * y_j and the
/// margins of channel i are computed on the result. `closed_loop_stable` is
/// then the verdict with every channel closed (the same for all channels).
/// Throws std::invalid_argument if the lists differ in length or repeat an
/// index.
std::vector<LoopMargins> ComputeLoopAtATimeMargins(const LinearModel& model,
                                                   const std::vector<int>& inputs,
                                                   const std::vector<int>& outputs,
                                                   double sign = +1.0, MarginOptions options = {});

/// Closes the listed pairs with u_in = r - sign * y_out (same inputs and
/// outputs as the model, r replacing u at the closed inputs):
///   K (m x p) with K(in_k, out_k) = sign,  E = (I + D K)^{-1}
///   A_cl = A - B K E C,  B_cl = B - B K E D,  C_cl = E C,  D_cl = E D.
/// Throws InputError if I + D K is singular (an algebraic loop that is not
/// well posed).
LinearModel CloseLoops(const LinearModel& model, const std::vector<int>& inputs,
                       const std::vector<int>& outputs, double sign = +1.0);

}  // namespace lvlin
