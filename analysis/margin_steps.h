#pragma once
// The named steps of ComputeLoopMargins (analysis/margins.h, "Method"), each
// with its own contract and its own tests (tests/analysis/test_margin_steps.cpp).
// ComputeLoopMargins classifies the poles, places the grid
// (MakeMarginSearchGrid), runs these steps in order and writes their results
// and its note into LoopMargins:
//
//   CountLoopPoles             step 4's verdict: P, Z, the slow and the
//                              near-axis poles, closed_loop_stable
//   ScanLoop, RefineScan       step 1: L on the grid, then bisected where the
//                              phase or the gain moves too fast
//   FindCrossingBrackets       step 2: neighbours between which log|L| or
//                              sin(arg L) changes sign
//   RefineCrossings            step 3: each bracket to its crossing by Brent,
//                              on the exact response, residual-checked
//   CountNyquistEncirclements  step 5: the winding of 1 + L along the
//                              imaginary axis indented round the axis poles
//
// The loop L is a LoopResponse (analysis/loop_response.h): steps 1, 2 and 5
// read its scan form, step 3 re-brackets on its exact response. Frequencies
// are in rad/s throughout.

#include <complex>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "analysis/loop_response.h"
#include "analysis/margins.h"
#include "analysis/pole_classification.h"

namespace lvlin::margin_steps {

/// L at one frequency of the scan.
struct LoopSample {
  double w = 0.0;              ///< rad/s
  std::complex<double> l;      ///< L(j w), never 0
};

/// Step 4 (done first: the grid and the contour need the poles). Counts the
/// open-loop poles into P (kUnstable), the near-axis and the slow ones (|s|
/// below `slow_limit_rad_s`, counted apart and out of P), the same for the
/// closed loop into Z, and sets closed_loop_stable (Z = 0 and no closed-loop
/// pole near the axis). Returns the largest real part of a slow closed-loop
/// pole (-inf if none), for the note.
double CountLoopPoles(const PoleClassification& open_loop, const PoleClassification& closed_loop,
                      double slow_limit_rad_s, LoopMargins* margins);

/// Step 1a: L's scan form on `grid` (ascending), on `threads` threads (0
/// every core); a frequency where L is a pole on the axis or exactly 0 is
/// left out. The result does not depend on the thread count.
std::vector<LoopSample> ScanLoop(const LoopResponse& loop, const std::vector<double>& grid, int threads);

/// Step 1b: breadth-first bisection in ln w of every neighbour pair whose
/// phase moves more than options.max_phase_step_deg or whose gain moves more
/// than options.max_gain_step_db, up to options.max_bisection_depth levels;
/// pairs both below options.magnitude_floor are left alone; a level that
/// would exceed options.max_refinement_evaluations midpoints in all is not
/// started. Returns true when the budget stopped it.
bool RefineScan(const LoopResponse& loop, std::vector<LoopSample>& samples, const MarginOptions& options);

struct CrossingBrackets {
  /// i: a gain or phase crossing lies between samples[i - 1] and samples[i].
  std::vector<std::size_t> after;
  /// The lowest frequency of a pair both below the magnitude floor (no
  /// crossing searched there); +inf if none.
  double noise_from_rad_s = std::numeric_limits<double>::infinity();
};

/// Step 2: a gain bracket where |L| - 1 changes sign, a phase bracket where
/// Im L / |L| changes sign with Re L < 0 at one end (arg L through -180, not
/// 0). Pairs both below `magnitude_floor` are no bracket.
CrossingBrackets FindCrossingBrackets(const std::vector<LoopSample>& samples, double magnitude_floor);

struct CrossingFrequencies {
  std::vector<double> gain_rad_s;   ///< |L| = 1, ascending
  std::vector<double> phase_rad_s;  ///< arg L = -180 (mod 360), ascending
  std::vector<std::complex<double>> gain_l, phase_l;  ///< the exact L at each
};

/// Step 3: each bracket refined by Brent in u = ln w to `rel_tol_freq`,
/// first on the scan form; then, when the scan form is not the exact one,
/// Newton steps on the exact response from that root with the scan form's
/// slope, the first iterate whose next step is below `rel_tol_freq` taken
/// (at most four evaluations), or
/// failing that a re-bracketing within 1e-9 .. 1e-2 of the scan's root (or
/// over the whole bracket) and Brent on the exact response. A root is kept
/// only if the exact response passes there: |log|L|| < 1e-3 (gain), |Im L|
/// < 1e-3 |L| with Re L < 0 (phase), so a sign change through a pole of L
/// is no crossing. Brackets run on `threads` threads; the result does not
/// depend on the count.
CrossingFrequencies RefineCrossings(const LoopResponse& loop, const std::vector<LoopSample>& samples,
                                    const std::vector<std::size_t>& brackets, double rel_tol_freq, int threads);

/// What step 5 needs of the loop beside L.
struct NyquistContourSpec {
  const PoleClassification* open_loop = nullptr;    ///< classified poles of L
  const PoleClassification* closed_loop = nullptr;  ///< zeros of 1 + L
  Eigen::VectorXcd open_loop_values, closed_loop_values;
  double slow_limit_rad_s = 0.0;  ///< the slow cluster, indented as one
  bool slow_poles = false;        ///< some open- or closed-loop pole is slow
  double w_lo = 0.0, w_hi = 0.0;  ///< the search range (rad/s)
  double one_plus_d = 1.0;        ///< 1 + L(infinity), where the contour closes
  int points_per_decade = 100;    ///< initial steps along the axis
  long max_evaluations = 200000;
};

struct NyquistCount {
  bool counted = false;      ///< false: the contour met a pole of L or a zero of 1 + L, or the budget ran out
  double winding_ccw = 0.0;  ///< counter-clockwise turns of 1 + L round 0
  int encirclements = 0;     ///< clockwise encirclements of -1 by L: -round(winding_ccw)
};

/// Step 5: the upper half of the Nyquist contour (the lower half mirrors
/// it), indented to the right round the open-loop poles within round-off of
/// the axis (and round the slow cluster at the origin), the argument of
/// 1 + L tracked until each step turns less than 0.5 rad.
NyquistCount CountNyquistEncirclements(const LoopResponse& loop, const NyquistContourSpec& spec);

}  // namespace lvlin::margin_steps
