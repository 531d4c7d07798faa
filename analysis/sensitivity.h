#pragma once
// Sensitivity and complementary sensitivity of a SISO loop:
//   S = 1 / (1 + L),  T = L / (1 + L),  S + T = 1,
// L(j w) the loop transfer (sign included) closed by unity negative
// feedback. |S| is the closed loop's amplification of output disturbances
// and its peak Ms = max |S| = 1 / min |1 + L| is the inverse of the
// distance of the Nyquist curve to -1; |T| the closed loop's response to
// the command and to sensor noise, peak Mt. They bound the classical
// margins (a loop with peak Ms has gain margin at least Ms / (Ms - 1) and
// phase margin at least 2 asin(1 / (2 Ms))), and the balanced disk margin
// (skew 0, analysis/disk_margins.h) is alpha = 1 / max |S - 1/2| =
// 2 / max |S - T|.
//
// Units: magnitudes in dB (20 log10), frequencies in Hz.

#include <complex>
#include <vector>

#include "analysis/frequency_response.h"

namespace lvlin {

struct SensitivityPeak {
  double peak_db = 0;  ///< 20 log10 of the largest |S| (or |T|) on the grid
  double freq_hz = 0;  ///< where it is
};

struct LoopSensitivity {
  std::vector<double> freq_hz;
  std::vector<double> s_db, t_db;  ///< 20 log10 |S|, |T|; +inf where 1 + L = 0 exactly
  SensitivityPeak s_peak, t_peak;
};

/// S and T of the loop whose L(j 2 pi f) is `loop` (its response and
/// freq_hz; empty gives empty curves and zero peaks).
LoopSensitivity ComputeLoopSensitivity(const BodeCurve& loop);

/// Lower bounds of the classical margins implied by a sensitivity peak Ms
/// (linear): the loop tolerates gain factors in [Ms / (Ms + 1), Ms / (Ms - 1)]
/// (as dB: gain_reduction_db < 0 < gain_increase_db, +inf for Ms <= 1) and
/// phase rotations up to 2 asin(min(1, 1 / (2 Ms))) (degrees).
struct SensitivityMarginBounds {
  double gain_increase_db = 0, gain_reduction_db = 0, phase_deg = 0;
};
SensitivityMarginBounds MarginBoundsFromPeak(double ms_linear);

}  // namespace lvlin
