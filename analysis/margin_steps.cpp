#include "analysis/margin_steps.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <utility>

#include "lib/errors.h"
#include "lib/parallel_for.h"

namespace lvlin::margin_steps {
namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Brent's zero finder (Brent 1973, ch. 4, "zeroin"): f(a), f(b) of opposite
// sign; returns a root to within xtol (absolute).
double Brent(const std::function<double(double)>& f, double a, double b, double fa, double fb,
             double xtol) {
  double c = a, fc = fa, d = b - a, e = d;
  for (int iter = 0; iter < 200; ++iter) {
    if ((fb > 0 && fc > 0) || (fb < 0 && fc < 0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = 2.0 * kEps * std::abs(b) + 0.5 * xtol;
    const double xm = 0.5 * (c - b);
    if (std::abs(xm) <= tol1 || fb == 0.0) return b;
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * xm * s;
        q = 1.0 - s;
      } else {
        q = fa / fc;
        r = fb / fc;
        p = s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol1 ? d : (xm > 0 ? tol1 : -tol1);
    fb = f(b);
  }
  return b;
}

// Nyquist winding: accumulates arg(1 + L) along a path s(t), bisecting
// until each step turns less than 0.5 rad and changes |1 + L| by less than a
// factor e. Returns false if the path hits a pole or a zero of 1 + L.
class ArgTracker {
 public:
  ArgTracker(const LoopResponse& loop, long max_evaluations)
      : loop_(loop), budget_(max_evaluations) {}

  bool Track(const std::function<cd(double)>& path, double t0, double t1, int initial_steps) {
    cd f0;
    if (!F(path(t0), f0)) return false;
    if (!have_last_) {
      last_ = f0;
      have_last_ = true;
    } else {
      total_ += std::arg(f0 / last_);
    }
    for (int i = 1; i <= initial_steps; ++i) {
      const double ta = t0 + (t1 - t0) * (i - 1) / initial_steps;
      const double tb = t0 + (t1 - t0) * i / initial_steps;
      cd fb;
      if (!F(path(tb), fb)) return false;
      if (!Step(path, ta, last_, tb, fb, 0)) return false;
      last_ = fb;
    }
    return true;
  }

  // Joins the path's end to a final value (the loop at infinity).
  void Close(cd f_end) { total_ += std::arg(f_end / last_); }

  double total() const { return total_; }

 private:
  bool F(cd s, cd& f) {
    if (--budget_ < 0) return false;
    const std::optional<cd> l = loop_.TryScanAt(s);
    if (!l) return false;
    f = 1.0 + *l;
    return std::abs(f) > 0.0 && std::isfinite(std::abs(f));
  }

  bool Step(const std::function<cd(double)>& path, double ta, cd fa, double tb, cd fb,
            int depth) {
    const double d = std::arg(fb / fa);
    const double g = std::abs(std::log(std::abs(fb) / std::abs(fa)));
    if ((std::abs(d) < 0.5 && g < 1.0) || depth > 40) {
      total_ += d;
      return true;
    }
    const double tm = 0.5 * (ta + tb);
    cd fm;
    if (!F(path(tm), fm)) return false;
    return Step(path, ta, fa, tm, fm, depth + 1) && Step(path, tm, fm, tb, fb, depth + 1);
  }

  const LoopResponse& loop_;
  long budget_;
  double total_ = 0.0;
  cd last_ = 1.0;
  bool have_last_ = false;
};

}  // namespace

double CountLoopPoles(const PoleClassification& olc, const PoleClassification& clc, double slow_limit,
                      LoopMargins* margins) {
  LoopMargins& res = *margins;
  auto slow = [slow_limit](cd l) { return std::abs(l) < slow_limit; };
  for (const ClassifiedPole& p : olc.poles) {
    if (slow(p.value)) {
      ++res.open_loop_slow_poles;
      continue;
    }
    if (p.side == PoleSide::kUnstable) ++res.open_loop_unstable_poles;
    if (p.side == PoleSide::kNearAxis) ++res.open_loop_imaginary_axis_poles;
  }
  double slow_cl_max_re = -std::numeric_limits<double>::infinity();
  for (const ClassifiedPole& p : clc.poles) {
    if (slow(p.value)) {
      ++res.closed_loop_slow_poles;
      slow_cl_max_re = std::max(slow_cl_max_re, p.value.real());
      continue;
    }
    if (p.side == PoleSide::kUnstable) ++res.closed_loop_unstable_poles;
    if (p.side == PoleSide::kNearAxis) ++res.closed_loop_imaginary_axis_poles;
  }
  res.closed_loop_stable =
      res.closed_loop_unstable_poles == 0 && res.closed_loop_imaginary_axis_poles == 0;
  return slow_cl_max_re;
}

std::vector<LoopSample> ScanLoop(const LoopResponse& loop, const std::vector<double>& grid, int threads) {
  std::vector<LoopSample> coarse(grid.size());
  std::vector<char> coarse_ok(grid.size(), 0);
  ParallelFor(grid.size(), threads, [&](size_t i) {
    // A pole on the axis at w: skipped; crossings next to it are still bracketed.
    const std::optional<cd> l = loop.TryScan(grid[i]);
    if (l && std::abs(*l) > 0.0) {
      coarse[i] = {grid[i], *l};
      coarse_ok[i] = 1;
    }
  });
  std::vector<LoopSample> samples;
  samples.reserve(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    if (coarse_ok[i]) samples.push_back(coarse[i]);
  }
  return samples;
}

bool RefineScan(const LoopResponse& loop, std::vector<LoopSample>& samples, const MarginOptions& opt) {
  long budget = opt.max_refinement_evaluations;
  for (int depth = 0; depth < opt.max_bisection_depth; ++depth) {
    // The pairs of this level to bisect (after sample i - 1, before sample i).
    std::vector<size_t> split;
    for (size_t i = 1; i < samples.size(); ++i) {
      const LoopSample &a = samples[i - 1], &b = samples[i];
      const double dphase = std::abs(std::arg(b.l / a.l)) * 180.0 / kPi;
      const double dgain = std::abs(20.0 * std::log10(std::abs(b.l) / std::abs(a.l)));
      const bool noise = std::abs(a.l) < opt.magnitude_floor && std::abs(b.l) < opt.magnitude_floor;
      if (!noise && b.w / a.w - 1.0 >= 1e-12 &&
          (dphase > opt.max_phase_step_deg || dgain > opt.max_gain_step_db)) {
        split.push_back(i);
      }
    }
    // A level that does not fit the budget is not started: the grid stays
    // uniformly refined (breadth-first).
    if (static_cast<long>(split.size()) > budget) return true;
    budget -= static_cast<long>(split.size());
    // The midpoints, evaluated on all threads (each into its own slot).
    std::vector<LoopSample> mid(split.size());
    std::vector<char> ok(split.size(), 0);
    ParallelFor(split.size(), opt.threads, [&](size_t k) {
      const LoopSample &a = samples[split[k] - 1], &b = samples[split[k]];
      const double wm = std::sqrt(a.w * b.w);
      const std::optional<cd> lm = loop.TryScan(wm);  // none at a pole on the axis: leave the gap
      if (lm && std::abs(*lm) > 0.0) {
        mid[k] = {wm, *lm};
        ok[k] = 1;
      }
    });
    bool added = false;
    std::vector<LoopSample> next;
    next.reserve(samples.size() + split.size());
    size_t k = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      if (k < split.size() && split[k] == i) {
        if (ok[k]) {
          next.push_back(mid[k]);
          added = true;
        }
        ++k;
      }
      next.push_back(samples[i]);
    }
    samples.swap(next);
    if (!added) break;
  }
  return false;
}


CrossingBrackets FindCrossingBrackets(const std::vector<LoopSample>& samples, double magnitude_floor) {
  CrossingBrackets out;
  for (size_t i = 1; i < samples.size(); ++i) {
    const LoopSample &a = samples[i - 1], &b = samples[i];
    if (std::abs(a.l) < magnitude_floor && std::abs(b.l) < magnitude_floor) {
      out.noise_from_rad_s = std::min(out.noise_from_rad_s, a.w);
      continue;  // round-off level: no crossing searched (see MarginOptions)
    }
    const bool gain = (std::abs(a.l) < 1.0) != (std::abs(b.l) < 1.0);
    const double pa = a.l.imag() / std::abs(a.l), pb = b.l.imag() / std::abs(b.l);
    const bool phase = (pa < 0) != (pb < 0) && (a.l.real() < 0 || b.l.real() < 0);
    if (gain || phase) out.after.push_back(i);
  }
  return out;
}

CrossingFrequencies RefineCrossings(const LoopResponse& loop, const std::vector<LoopSample>& samples,
                                    const std::vector<std::size_t>& brackets, double rel_tol_freq, int threads) {
  const double xtol = rel_tol_freq;  // in u = ln w, absolute == relative in w
  // ln |L| and sin arg L at w = e^u, NaN at a pole (Brent and the bracket
  // checks below treat a NaN as no sign).
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const auto log_gain = [](const std::optional<cd>& l) { return l ? std::log(std::abs(*l)) : kNaN; };
  const auto sin_phase = [](const std::optional<cd>& l) { return l ? l->imag() / std::abs(*l) : kNaN; };
  using Measure = double (*)(const std::optional<cd>&);
  const Measure gain_of = log_gain, phase_of = sin_phase;
  // The crossing of measure(L) = 0 in [ua, ub], and the exact L there when
  // the search already has it.
  struct Root {
    double u = 0.0;
    std::optional<cd> l;
  };
  auto root = [&](Measure measure, double ua, double ub, double fa, double fb) -> Root {
    const std::function<double(double)> scan_f = [&](double u) { return measure(loop.TryScan(std::exp(u))); };
    const std::function<double(double)> f = [&](double u) { return measure(loop.TryL(std::exp(u))); };
    const double u0 = Brent(scan_f, ua, ub, fa, fb, xtol);
    if (loop.scan_form() == LoopScanForm::kExact) return {u0, std::nullopt};
    // Newton on the exact response with the scan form's slope: the forms
    // differ by at most the scan's checked error, so each step shrinks the
    // distance to the exact root by about that factor. A Newton iterate (not
    // the scan's root itself) is accepted once the step it would take next
    // is below xtol: usually the first, after two exact evaluations.
    const double h = 1e-6;
    const double slope = (scan_f(u0 + h) - scan_f(u0 - h)) / (2.0 * h);
    if (std::isfinite(slope) && slope != 0.0) {
      double u = u0;
      for (int iter = 0; iter < 4 && u > ua && u < ub; ++iter) {
        const std::optional<cd> l = loop.TryL(std::exp(u));
        const double fu = measure(l);
        if (!std::isfinite(fu)) break;
        const double step = fu / slope;
        if (iter > 0 && std::abs(step) <= xtol) return {u, l};
        u -= step;
      }
    }
    // Otherwise re-bracketed on the exact response within 1e-9 .. 1e-2 of
    // the scan's root, or over the whole bracket.
    for (double delta = 1e-9; delta <= 1e-2; delta *= 10) {
      const double a = std::max(ua, u0 - delta), b = std::min(ub, u0 + delta);
      const double ea = f(a), eb = f(b);
      if (std::isfinite(ea) && std::isfinite(eb) && (ea < 0) != (eb < 0)) return {Brent(f, a, b, ea, eb, xtol), std::nullopt};
    }
    const double ea = f(ua), eb = f(ub);
    if (std::isfinite(ea) && std::isfinite(eb) && (ea < 0) != (eb < 0)) return {Brent(f, ua, ub, ea, eb, xtol), std::nullopt};
    return {u0, std::nullopt};  // rejected by the residual test below if it is no root of L
  };

  constexpr double kNone = -1.0;
  std::vector<double> gain_at(brackets.size(), kNone), phase_at(brackets.size(), kNone);
  std::vector<cd> gain_l(brackets.size()), phase_l(brackets.size());
  ParallelFor(brackets.size(), threads, [&](size_t k) {
    const LoopSample &a = samples[brackets[k] - 1], &b = samples[brackets[k]];
    const double ua = std::log(a.w), ub = std::log(b.w);
    const double ga = std::log(std::abs(a.l)), gb = std::log(std::abs(b.l));
    if ((ga < 0) != (gb < 0)) {
      const Root r = root(gain_of, ua, ub, ga, gb);
      const std::optional<cd> l = r.l ? r.l : loop.TryL(std::exp(r.u));
      if (l && std::abs(log_gain(l)) < 1e-3) {
        gain_at[k] = std::exp(r.u);
        gain_l[k] = *l;
      }
    }
    const double pa = a.l.imag() / std::abs(a.l), pb = b.l.imag() / std::abs(b.l);
    if ((pa < 0) != (pb < 0) && (a.l.real() < 0 || b.l.real() < 0)) {
      const Root r = root(phase_of, ua, ub, pa, pb);
      const double w = std::exp(r.u);
      const cd l = r.l ? *r.l : loop.L(w);
      if (std::abs(l.imag()) < 1e-3 * std::abs(l) && l.real() < 0) {
        phase_at[k] = w;
        phase_l[k] = l;
      }
    }
  });
  CrossingFrequencies out;
  for (size_t k = 0; k < brackets.size(); ++k) {
    if (gain_at[k] != kNone) {
      out.gain_rad_s.push_back(gain_at[k]);
      out.gain_l.push_back(gain_l[k]);
    }
    if (phase_at[k] != kNone) {
      out.phase_rad_s.push_back(phase_at[k]);
      out.phase_l.push_back(phase_l[k]);
    }
  }
  return out;
}

NyquistCount CountNyquistEncirclements(const LoopResponse& loop, const NyquistContourSpec& spec) {
  const PoleClassification& olc = *spec.open_loop;
  const PoleClassification& clc = *spec.closed_loop;
  const Eigen::VectorXcd& ol = spec.open_loop_values;
  const Eigen::VectorXcd& cl = spec.closed_loop_values;
  const double slow_limit = spec.slow_limit_rad_s;
  const double w_lo = spec.w_lo, w_hi = spec.w_hi;
  auto slow = [slow_limit](cd l) { return std::abs(l) < slow_limit; };
  // Open-loop poles within round-off of the axis (not in P): at the
  // origin, and at +j w_k; the contour passes to their right.
  bool origin_pole = spec.slow_poles;
  std::vector<double> axis_w;
  for (const ClassifiedPole& p : olc.poles) {
    if (slow(p.value) || p.side != PoleSide::kNearAxis) continue;
    if (p.near_origin) {
      origin_pole = true;
    } else if (p.value.imag() > 0) {
      axis_w.push_back(p.value.imag());
    }
  }
  std::sort(axis_w.begin(), axis_w.end());
  std::vector<double> merged;
  for (double w : axis_w) {
    if (merged.empty() || w > merged.back() * (1 + 1e-8)) merged.push_back(w);
  }
  // Indentation radii: well inside the distance to every other pole of L
  // and zero of 1 + L, and beyond the round-off disc of the poles at the
  // centre (those within 4 round-off radii of it), so that the contour
  // passes to the right of wherever rounding may have moved them.
  auto radius = [&](cd centre) {
    double r = std::numeric_limits<double>::infinity(), spread = 0.0;
    std::vector<const ClassifiedPole*> at_centre;
    for (const PoleClassification* set : {&olc, &clc}) {
      for (const ClassifiedPole& p : set->poles) {
        const double dist = std::abs(p.value - centre);
        if (dist > 4.0 * p.roundoff_radius + 1e-300) {
          r = std::min(r, dist);
        } else {
          at_centre.push_back(&p);
        }
      }
    }
    if (!std::isfinite(r)) r = std::max(1.0, std::abs(centre));
    for (const ClassifiedPole* p : at_centre) {
      spread = std::max(spread, std::abs(p->value - centre) + std::min(p->roundoff_radius, 0.25 * r));
    }
    return std::max(1e-2 * r, 2.0 * spread);
  };
  ArgTracker tracker(loop, spec.max_evaluations);
  bool ok = true;
  double w_start = 0.0;
  if (origin_pole) {
    double r0 = radius(0.0);
    if (spec.slow_poles) {
      // Around the whole slow cluster: between the limit and the nearest
      // pole of L or zero of 1 + L outside it.
      double nearest = std::numeric_limits<double>::infinity();
      for (const cd& l : ol)
        if (!slow(l)) nearest = std::min(nearest, std::abs(l));
      for (const cd& l : cl)
        if (!slow(l)) nearest = std::min(nearest, std::abs(l));
      r0 = std::isfinite(nearest) ? std::sqrt(slow_limit * nearest) : 2.0 * slow_limit;
    }
    ok = tracker.Track([&](double th) { return std::polar(r0, th); }, 0.0, kPi / 2, 16);
    w_start = r0;
  }
  // Axis segments between the indentations.
  std::vector<std::pair<double, double>> segments;  // [w_a, w_b]
  std::vector<std::pair<double, double>> arcs;      // (centre, radius) following each segment
  double w_a = w_start;
  for (double wk : merged) {
    const double rk = std::min(radius(cd(0, wk)), 0.5 * wk);
    segments.push_back({w_a, wk - rk});
    arcs.push_back({wk, rk});
    w_a = wk + rk;
  }
  segments.push_back({w_a, std::max(w_hi, w_a * 10)});
  for (size_t k = 0; ok && k < segments.size(); ++k) {
    double a = segments[k].first, b = segments[k].second;
    if (a < w_lo && b > w_lo) {  // linear from (near) zero up to the log grid
      ok = tracker.Track([](double w) { return cd(0, w); }, a, w_lo, 8);
      a = w_lo;
    }
    if (ok && b > a) {
      if (a > 0) {
        const int steps = std::max(8, static_cast<int>(std::log10(b / a) * spec.points_per_decade));
        ok = tracker.Track([](double u) { return cd(0, std::exp(u)); }, std::log(a), std::log(b),
                           steps);
      } else {
        ok = tracker.Track([](double w) { return cd(0, w); }, a, b, 8);
      }
    }
    if (ok && k < arcs.size()) {
      const double wk = arcs[k].first, rk = arcs[k].second;
      ok = tracker.Track([=](double th) { return cd(0, wk) + std::polar(rk, th); }, -kPi / 2,
                         kPi / 2, 16);
    }
  }
  NyquistCount count;
  if (!ok) return count;
  tracker.Close(cd(spec.one_plus_d, 0.0));
  count.counted = true;
  count.winding_ccw = tracker.total() / kPi;
  count.encirclements = -static_cast<int>(std::lround(count.winding_ccw));
  return count;
}

}  // namespace lvlin::margin_steps
