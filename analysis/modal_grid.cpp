#include "analysis/modal_grid.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "lib/option_check.h"

namespace lvlin {

void AppendModalFrequencies(std::complex<double> lambda, double w_lo_rad_s, double w_hi_rad_s,
                            int points, double halfwidths, bool avoid_centre,
                            std::vector<double>& grid_rad_s) {
  if (!(lambda.imag() > 0.0)) return;
  const double wd = lambda.imag();
  const double half = std::max(std::abs(lambda.real()), 1e-6 * std::abs(lambda));
  for (int i = 0; i < points; ++i) {
    const double t = points > 1 ? -halfwidths + 2.0 * halfwidths * i / (points - 1) : 0.0;
    if (avoid_centre && std::abs(t) < 0.25) continue;  // never sample the pole itself
    const double w = wd + t * half;
    if (w > w_lo_rad_s && w < w_hi_rad_s) grid_rad_s.push_back(w);
  }
}

std::string ModalGridOptions::Validate() const {
  return OptionCheck()
      .AtLeast("points_per_mode", points_per_mode, 1)
      .Positive("core_halfwidths", core_halfwidths)
      .Exceeds("tail_ratio", tail_ratio, 1)
      .Positive("mode_halfwidths", mode_halfwidths)
      .Positive("max_log_step_halfwidths", max_log_step_halfwidths)
      .message();
}

std::vector<double> ModalResponseGridHz(const FrequencyGridSpec& spec,
                                        const std::vector<std::complex<double>>& eigenvalues,
                                        const ModalGridOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("ModalResponseGridHz: " + problem);
  std::vector<double> grid_hz = LogGridHz(spec);
  // Relative step of the log grid: w_{i+1} / w_i - 1.
  const double log_step = std::pow(spec.fmax_hz / spec.fmin_hz, 1.0 / (spec.n - 1)) - 1.0;
  const double to_rad = 2.0 * std::numbers::pi;
  std::vector<double> modal_rad_s;
  for (const std::complex<double>& l : eigenvalues) {
    if (!(std::isfinite(l.real()) && std::isfinite(l.imag()))) continue;
    const double half = std::max(std::abs(l.real()), 1e-6 * std::abs(l));
    if (log_step * l.imag() <= options.max_log_step_halfwidths * half) continue;
    const bool undamped = std::abs(l.real()) <= 1e-9 * std::abs(l);
    const double w_lo = to_rad * spec.fmin_hz, w_hi = to_rad * spec.fmax_hz;
    AppendModalFrequencies(l, w_lo, w_hi, options.points_per_mode, options.core_halfwidths, undamped, modal_rad_s);
    for (double t = options.core_halfwidths * options.tail_ratio; t <= options.mode_halfwidths * (1 + 1e-12);
         t *= options.tail_ratio)
      for (const double w : {l.imag() - t * half, l.imag() + t * half})
        if (w > w_lo && w < w_hi) modal_rad_s.push_back(w);
  }
  for (double w : modal_rad_s) grid_hz.push_back(w / to_rad);
  std::sort(grid_hz.begin(), grid_hz.end());
  grid_hz.erase(std::unique(grid_hz.begin(), grid_hz.end()), grid_hz.end());
  return grid_hz;
}

}  // namespace lvlin
