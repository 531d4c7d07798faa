#include "analysis/sensitivity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace lvlin {
namespace {

double Db(double v) { return v > 0 ? 20.0 * std::log10(v) : -std::numeric_limits<double>::infinity(); }

}  // namespace

LoopSensitivity ComputeLoopSensitivity(const BodeCurve& loop) {
  LoopSensitivity r;
  r.freq_hz = loop.freq_hz;
  const std::size_t n = loop.response.size();
  r.s_db.resize(n);
  r.t_db.resize(n);
  double s_best = -1, t_best = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const std::complex<double> l = loop.response[i];
    const double den = std::abs(1.0 + l);
    const double s = den > 0 ? 1.0 / den : std::numeric_limits<double>::infinity();
    const double t = den > 0 ? std::abs(l) / den : std::numeric_limits<double>::infinity();
    r.s_db[i] = Db(s);
    r.t_db[i] = Db(t);
    if (s > s_best) {
      s_best = s;
      r.s_peak = {r.s_db[i], loop.freq_hz[i]};
    }
    if (t > t_best) {
      t_best = t;
      r.t_peak = {r.t_db[i], loop.freq_hz[i]};
    }
  }
  return r;
}

SensitivityMarginBounds MarginBoundsFromPeak(double ms) {
  // |1 + L| >= 1 / Ms everywhere: the Nyquist curve stays outside the circle
  // of radius 1 / Ms about -1, which it would have to cross for a gain
  // factor k (at -1/k on the real axis) or a phase rotation phi (at
  // |1 + e^{j phi}| = 2 sin(phi / 2) from -1) to destabilise the loop.
  SensitivityMarginBounds b;
  b.gain_increase_db = ms > 1 ? Db(ms / (ms - 1)) : std::numeric_limits<double>::infinity();
  b.gain_reduction_db = Db(ms / (ms + 1));
  b.phase_deg = 2.0 * std::asin(std::min(1.0, 1.0 / (2.0 * ms))) * 180.0 / std::numbers::pi;
  return b;
}

}  // namespace lvlin
