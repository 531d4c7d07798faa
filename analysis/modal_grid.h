#pragma once
// Frequency grids placed by the modes of A
//
// A mode lambda = -sigma + j w_d of a lightly damped system makes |G(j w)|
// peak within a few sigma of w_d; near the top the peak is the Lorentzian
//
//     |G|^2 ~ 1 / (sigma^2 + (w - w_peak)^2),
//
// so a sample at w_peak +- delta reads 10 log10(1 + (delta / sigma)^2) dB
// low: 0.04 dB at delta = 0.1 sigma, 0.17 dB at delta = 0.2 sigma. A
// logarithmic grid of k points per decade steps by w (10^(1/k) - 1), far
// more than sigma = zeta w for a bending mode (zeta ~ 0.005): 400 points
// over 5 decades step by 2.9% of w, i.e. 5.8 sigma at zeta = 0.005.
//
// Both the margin search (analysis/margins.h) and the responses a report
// tabulates and plots therefore add points around every mode:
//   AppendModalFrequencies  `points` equally spaced over w_d +- halfwidths * h,
//                           h = max(sigma, 1e-6 |lambda|), the centre left out
//                           for a pole on the imaginary axis;
//   ModalResponseGridHz     a log grid in Hz merged with such points (0.2 h
//                           apart over +-1 h, then offsets growing by sqrt(2)
//                           out to +-8 h) for every mode the log grid
//                           would undersample, so every lightly damped peak
//                           is drawn within 0.1 dB of its true height
//                           (tests/analysis/test_modal_grid.cpp measures it on
//                           the lift-off model and on synthetic modes).

#include <complex>
#include <string>
#include <vector>

#include "analysis/frequency_response.h"

namespace lvlin {

/// Appends to `grid_rad_s` the frequencies w_d + t * h for `points` values
/// of t equally spaced over [-halfwidths, halfwidths] (t = 0 alone when
/// points == 1), h = max(|Re lambda|, 1e-6 |lambda|), w_d = Im lambda,
/// keeping those strictly inside (w_lo, w_hi). Nothing for Im lambda <= 0
/// (each conjugate pair counts once). With `avoid_centre` (a pole on the
/// imaginary axis, where sI - A is singular at w_d) points with |t| < 0.25
/// are left out. The grid is not sorted.
void AppendModalFrequencies(std::complex<double> lambda, double w_lo_rad_s, double w_hi_rad_s,
                            int points, double halfwidths, bool avoid_centre,
                            std::vector<double>& grid_rad_s);

struct ModalGridOptions {
  /// Points per mode equally spaced over the core, w_d +- `core_halfwidths`
  /// half-widths: 11 over +-1 gives a step of 0.2 h, at most 0.1 h from a
  /// peak there: <= 0.04 dB low.
  int points_per_mode = 11;
  double core_halfwidths = 1.0;
  /// Beyond the core, where |G| falls off and the curve's shape, not its
  /// top, needs points, the offsets grow by `tail_ratio` out to
  /// `mode_halfwidths` (1.41 from 1 to 8: 6 points a side). 23 points a mode
  /// instead of 81 equally spaced over +-8 h, with the same peak accuracy:
  /// a 500-mode model's response grid is 6.5 times the log grid, not 21.
  double tail_ratio = 1.4142135623730951;
  double mode_halfwidths = 8.0;
  /// A mode gets points only when the log grid's step at w_d exceeds
  /// `max_log_step_halfwidths` * h (elsewhere the log grid resolves it).
  double max_log_step_halfwidths = 0.2;
  /// "" or the first bad field (lib/option_check.h): points_per_mode >= 1,
  /// core_halfwidths > 0, tail_ratio > 1, mode_halfwidths > 0 and
  /// max_log_step_halfwidths > 0.
  std::string Validate() const;
};

/// LogGridHz(spec) merged with AppendModalFrequencies points of every
/// eigenvalue (1/s) the log grid undersamples (see ModalGridOptions), sorted,
/// duplicates removed, inside [spec.fmin_hz, spec.fmax_hz]. The centre of a
/// mode with |Re lambda| <= 1e-9 |lambda| (numerically undamped) is left out.
/// Throws std::invalid_argument "ModalResponseGridHz: <Validate()>" for bad
/// options, and as LogGridHz for a bad spec.
std::vector<double> ModalResponseGridHz(const FrequencyGridSpec& spec,
                                        const std::vector<std::complex<double>>& eigenvalues,
                                        const ModalGridOptions& options = {});

}  // namespace lvlin
