#include "analysis/margins.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "analysis/eigen_decomposition.h"
#include "analysis/frequency_response.h"
#include "analysis/loop_response.h"
#include "analysis/modal_grid.h"
#include "analysis/pole_classification.h"
#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/option_check.h"
#include "lib/parallel_for.h"

namespace lvlin {

namespace {

using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string Fmt(double x, int digits = 6) { return FormatNumber(x, digits); }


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

struct Sample {
  double w;
  cd l;
};

double WrapDeg180(double deg) {  // into (-180, 180]
  double r = std::remainder(deg, 360.0);
  if (r <= -180.0) r += 360.0;
  return r;
}

// Adaptive bisection in ln w, level by level: every neighbour pair whose
// phase or gain step exceeds the thresholds gets its geometric midpoint, then
// the new pairs are examined, up to max_bisection_depth levels. Two guards
// keep the work bounded when L is round-off noise (random phase, so every
// interval "needs" refinement and depth-first bisection costs 2^depth per
// interval):
//   - a pair whose two values are both below magnitude_floor is not refined
//     (no crossing is searched there, see the caller);
//   - at most max_refinement_evaluations midpoints in all; the levels are
//     breadth-first, so an exhausted budget leaves the grid uniformly refined.
// Returns true if the budget ran out.
bool Refine(const LoopResponse& loop, std::vector<Sample>& samples, const MarginOptions& opt) {
  long budget = opt.max_refinement_evaluations;
  for (int depth = 0; depth < opt.max_bisection_depth; ++depth) {
    // The pairs of this level to bisect (after sample i - 1, before sample i).
    std::vector<size_t> split;
    for (size_t i = 1; i < samples.size(); ++i) {
      const Sample &a = samples[i - 1], &b = samples[i];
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
    std::vector<Sample> mid(split.size());
    std::vector<char> ok(split.size(), 0);
    ParallelFor(split.size(), opt.threads, [&](size_t k) {
      const Sample &a = samples[split[k] - 1], &b = samples[split[k]];
      const double wm = std::sqrt(a.w * b.w);
      try {
        const cd lm = loop.Scan(wm);
        if (std::abs(lm) > 0.0) {
          mid[k] = {wm, lm};
          ok[k] = 1;
        }
      } catch (const InputError&) {  // a pole on the axis: leave the gap
      }
    });
    bool added = false;
    std::vector<Sample> next;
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
    try {
      f = 1.0 + loop_.ScanAt(s);
    } catch (const InputError&) {
      return false;
    }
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

LinearModel CloseLoops(const LinearModel& model, const std::vector<int>& inputs,
                       const std::vector<int>& outputs, double sign) {
  const int m = model.num_inputs(), p = model.num_outputs();
  if (inputs.size() != outputs.size()) {
    throw std::invalid_argument("CloseLoops: " + std::to_string(inputs.size()) + " inputs but " +
                                std::to_string(outputs.size()) + " outputs");
  }
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(m, p);
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (inputs[i] < 0 || inputs[i] >= m || outputs[i] < 0 || outputs[i] >= p) {
      throw std::out_of_range("CloseLoops: pair (input " + std::to_string(inputs[i]) +
                              ", output " + std::to_string(outputs[i]) + ") out of range");
    }
    k(inputs[i], outputs[i]) = sign;
  }
  const Eigen::MatrixXd i_dk = Eigen::MatrixXd::Identity(p, p) + model.D * k;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(i_dk);
  if (lu.rank() < p || lu.rcond() < 1e-12) {
    std::string pairs;
    for (size_t i = 0; i < inputs.size(); ++i) {
      pairs += (i ? ", " : "") + model.InputName(inputs[i]) + ":" +
               model.OutputName(outputs[i]);
    }
    throw InputError("closing the loops " + pairs +
                     " is not well posed: I + D K is singular (the feedthrough D cancels the "
                     "unity feedback)");
  }
  const Eigen::MatrixXd e_c = lu.solve(model.C);
  const Eigen::MatrixXd e_d = lu.solve(model.D);
  LinearModel r = model;
  r.A = model.A - model.B * k * e_c;
  r.B = model.B - model.B * k * e_d;
  r.C = e_c;
  r.D = e_d;
  return r;
}

LoopScanOptions ScanOptionsOf(const MarginOptions& options) {
  LoopScanOptions o;
  o.modal_min_states = options.modal_scan_min_states;
  o.triangular = options.triangular_scan;
  o.threads = options.threads;
  return o;
}

MarginSearchGrid MakeMarginSearchGrid(const Eigen::MatrixXd& a, const std::vector<ClassifiedPole>& ol,
                                      double bc, const MarginOptions& opt) {
  const double slow_limit = std::max(0.0, opt.slow_pole_limit_rad_s);
  auto slow = [slow_limit](cd l) { return std::abs(l) < slow_limit; };
  const double norm_a = a.rows() ? a.cwiseAbs().colwise().sum().maxCoeff() : 0.0;
  double lo_scale = std::numeric_limits<double>::infinity(), hi_scale = 0.0;
  for (const ClassifiedPole& p : ol) {
    const cd l = p.value;
    if (p.near_origin || slow(l)) continue;
    lo_scale = std::min(lo_scale, std::abs(l));
    hi_scale = std::max(hi_scale, std::abs(l));
  }
  if (bc > 0) {
    lo_scale = std::min(lo_scale, bc);
    hi_scale = std::max(hi_scale, bc);
  }
  if (!std::isfinite(lo_scale)) lo_scale = 1.0;
  hi_scale = std::max({hi_scale, norm_a, lo_scale});
  const double w_lo = opt.min_freq_rad_s > 0 ? opt.min_freq_rad_s : 1e-3 * lo_scale;
  const double w_hi = opt.max_freq_rad_s > 0 ? opt.max_freq_rad_s : 1e3 * hi_scale;
  if (!(w_hi > w_lo)) {
    throw std::invalid_argument("ComputeLoopMargins: empty frequency range");
  }
  std::vector<double> grid;
  const int n_base =
      std::max(2, static_cast<int>(std::ceil(std::log10(w_hi / w_lo) * opt.points_per_decade)) + 1);
  for (int i = 0; i < n_base; ++i) {
    grid.push_back(w_lo * std::pow(w_hi / w_lo, static_cast<double>(i) / (n_base - 1)));
  }
  for (const ClassifiedPole& p : ol)
    AppendModalFrequencies(p.value, w_lo, w_hi, opt.points_per_mode, opt.mode_halfwidths,
                           p.side == PoleSide::kNearAxis, grid);
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
  return {w_lo, w_hi, std::move(grid)};
}

std::string MarginOptions::Validate() const {
  return OptionCheck()
      .AtLeast("points_per_decade", points_per_decade, 1)
      .AtLeast("min_freq_rad_s", min_freq_rad_s, 0)
      .AtLeast("max_freq_rad_s", max_freq_rad_s, 0)
      .Require(min_freq_rad_s == 0 || max_freq_rad_s == 0 || min_freq_rad_s < max_freq_rad_s,
               "min_freq_rad_s (" + FormatNumber(min_freq_rad_s) + ") must be below max_freq_rad_s (" +
                   FormatNumber(max_freq_rad_s) + ")")
      .AtLeast("points_per_mode", points_per_mode, 0)
      .Positive("mode_halfwidths", mode_halfwidths)
      .Positive("max_phase_step_deg", max_phase_step_deg)
      .Positive("max_gain_step_db", max_gain_step_db)
      .InClosed("max_bisection_depth", max_bisection_depth, 0, 60)
      .AtLeast("magnitude_floor", magnitude_floor, 0)
      .AtLeast("max_refinement_evaluations", static_cast<double>(max_refinement_evaluations), 0)
      .AtLeast("max_nyquist_evaluations", static_cast<double>(max_nyquist_evaluations), 1)
      .InOpenClosed("rel_tol_freq", rel_tol_freq, 0, 1e-2)
      .AtLeast("modal_scan_min_states", modal_scan_min_states, 0)
      .AtLeast("slow_pole_limit_rad_s", slow_pole_limit_rad_s, 0)
      .AtLeast("threads", threads, 0)
      .message();
}

LoopMargins ComputeLoopMargins(const LinearModel& model, int input, int output, double sign,
                               MarginOptions opt) {
  if (const std::string problem = opt.Validate(); !problem.empty())
    throw std::invalid_argument("ComputeLoopMargins: " + problem);
  if (sign != 1.0 && sign != -1.0) {
    throw InputError("the loop sign must be +1 or -1, got " + Fmt(sign));
  }
  if (input < 0 || input >= model.num_inputs() || output < 0 || output >= model.num_outputs()) {
    throw std::out_of_range("ComputeLoopMargins: pair (input " + std::to_string(input) +
                            ", output " + std::to_string(output) + ") out of range");
  }
  LoopMargins res;
  res.input = model.InputName(input);
  res.output = model.OutputName(output);
  const std::string loop_name = res.input + ":" + res.output;

  LoopResponse loop(model, input, output, sign, {.method = opt.frequency_response_method});
  const LinearModel& siso = loop.siso();
  const double d = siso.D(0, 0);
  const double den = 1.0 + sign * d;
  if (!(std::abs(den) > 1e-12 * std::max(1.0, std::abs(d)))) {
    throw InputError("loop " + loop_name +
                     ": the closed loop is not well posed, 1 + L(infinity) = 0 (D = " + Fmt(d) +
                     ")");
  }
  const int n = model.num_states();

  // --- Open and closed loop eigenvalues -----------------------------------
  // The open loop's eigendecomposition is shared when the caller has it
  // (MarginOptions::open_loop_eigen); its vectors are needed only for the
  // modal scan of a large model.
  const bool modal_scan = n >= opt.modal_scan_min_states && opt.modal_scan_min_states > 0;
  std::shared_ptr<const EigenDecomposition> eig = opt.open_loop_eigen;
  if (eig) {
    CheckEigenDecompositionOf(model.A, *eig, "ComputeLoopMargins");
  } else if (modal_scan) {
    eig = std::make_shared<const EigenDecomposition>(ComputeEigenDecomposition(model.A));
  }
  // Classified by analysis/pole_classification.h (balanced, per-eigenvalue
  // round-off radius); a shared decomposition without eigenvalue conditions
  // is classified from A.
  const PoleClassification olc = eig && eig->value_rcond.size() == eig->values.size()
                                     ? ClassifyPoles(*eig)
                                     : ClassifyPoles(model.A);
  const Eigen::VectorXcd ol = eig ? eig->values : olc.Values();
  // The scan form of steps 1, 2 and 5 (analysis/loop_response.h).
  loop.ChooseScanForm(eig.get(), ScanOptionsOf(opt));
  const Eigen::MatrixXd a_cl = model.A - (sign / den) * siso.B * siso.C;
  const PoleClassification clc = ClassifyPoles(a_cl);
  const Eigen::VectorXcd cl = clc.Values();
  res.closed_loop_poles.assign(cl.data(), cl.data() + cl.size());
  const double slow_limit = std::max(0.0, opt.slow_pole_limit_rad_s);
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

  // --- Frequency grid ------------------------------------------------------
  const double bc = siso.B.norm() * siso.C.norm();
  const MarginSearchGrid search = MakeMarginSearchGrid(model.A, olc.poles, bc, opt);
  const double w_lo = search.min_freq_rad_s, w_hi = search.max_freq_rad_s;
  const std::vector<double>& grid = search.freq_rad_s;

  // The grid, evaluated on all threads (each point into its own slot).
  std::vector<Sample> coarse(grid.size());
  std::vector<char> coarse_ok(grid.size(), 0);
  ParallelFor(grid.size(), opt.threads, [&](size_t i) {
    try {
      const cd l = loop.Scan(grid[i]);
      if (std::abs(l) > 0.0) {
        coarse[i] = {grid[i], l};
        coarse_ok[i] = 1;
      }
    } catch (const InputError&) {
      // a pole on the axis at w: skipped; crossings next to it are still bracketed
    }
  });
  std::vector<Sample> samples;
  samples.reserve(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    if (coarse_ok[i]) samples.push_back(coarse[i]);
  }
  const bool budget_exhausted = Refine(loop, samples, opt);

  // --- Crossings: sign changes of smooth functions, refined by Brent -------
  const double xtol = opt.rel_tol_freq;  // in u = ln w, absolute == relative in w
  auto log_gain = [&](double u) { return std::log(std::abs(loop.L(std::exp(u)))); };
  auto sin_phase = [&](double u) {
    const cd l = loop.L(std::exp(u));
    return l.imag() / std::abs(l);
  };
  auto safe = [&](const std::function<double(double)>& f) {
    return [&, f](double u) {
      try {
        return f(u);
      } catch (const InputError&) {
        return std::numeric_limits<double>::quiet_NaN();
      }
    };
  };
  const auto gain_fn = safe(log_gain);
  const auto phase_fn = safe(sin_phase);
  const auto scan_gain_fn = safe([&](double u) { return std::log(std::abs(loop.Scan(std::exp(u)))); });
  const auto scan_phase_fn = safe([&](double u) {
    const cd l = loop.Scan(std::exp(u));
    return l.imag() / std::abs(l);
  });
  // A root of the exact function f in [ua, ub], bracketed from the scan's
  // root (the same function when there is no modal scan).
  auto root = [&](const std::function<double(double)>& scan_f, const std::function<double(double)>& f,
                  double ua, double ub, double fa, double fb) {
    const double u = Brent(scan_f, ua, ub, fa, fb, xtol);
    if (loop.scan_form() == LoopScanForm::kExact) return u;
    for (double delta = 1e-9; delta <= 1e-2; delta *= 10) {
      const double a = std::max(ua, u - delta), b = std::min(ub, u + delta);
      const double ea = f(a), eb = f(b);
      if (std::isfinite(ea) && std::isfinite(eb) && (ea < 0) != (eb < 0)) {
        return Brent(f, a, b, ea, eb, xtol);
      }
    }
    const double ea = f(ua), eb = f(ub);
    if (std::isfinite(ea) && std::isfinite(eb) && (ea < 0) != (eb < 0)) {
      return Brent(f, ua, ub, ea, eb, xtol);
    }
    return u;  // rejected by the residual test below if it is no root of L
  };

  // Brackets in order; each is refined independently, on all threads.
  std::vector<double> gain_roots, phase_roots;
  double noise_from_w = std::numeric_limits<double>::infinity();
  std::vector<size_t> brackets;
  for (size_t i = 1; i < samples.size(); ++i) {
    const Sample &a = samples[i - 1], &b = samples[i];
    if (std::abs(a.l) < opt.magnitude_floor && std::abs(b.l) < opt.magnitude_floor) {
      noise_from_w = std::min(noise_from_w, a.w);
      continue;  // round-off level: no crossing searched (see MarginOptions)
    }
    const bool gain = (std::abs(a.l) < 1.0) != (std::abs(b.l) < 1.0);
    const double pa = a.l.imag() / std::abs(a.l), pb = b.l.imag() / std::abs(b.l);
    const bool phase = (pa < 0) != (pb < 0) && (a.l.real() < 0 || b.l.real() < 0);
    if (gain || phase) brackets.push_back(i);
  }
  constexpr double kNone = -1.0;
  std::vector<double> gain_at(brackets.size(), kNone), phase_at(brackets.size(), kNone);
  ParallelFor(brackets.size(), opt.threads, [&](size_t k) {
    const Sample &a = samples[brackets[k] - 1], &b = samples[brackets[k]];
    const double ua = std::log(a.w), ub = std::log(b.w);
    const double ga = std::log(std::abs(a.l)), gb = std::log(std::abs(b.l));
    if ((ga < 0) != (gb < 0)) {
      const double u = root(scan_gain_fn, gain_fn, ua, ub, ga, gb);
      if (std::abs(gain_fn(u)) < 1e-3) gain_at[k] = std::exp(u);
    }
    const double pa = a.l.imag() / std::abs(a.l), pb = b.l.imag() / std::abs(b.l);
    if ((pa < 0) != (pb < 0) && (a.l.real() < 0 || b.l.real() < 0)) {
      const double u = root(scan_phase_fn, phase_fn, ua, ub, pa, pb);
      const double w = std::exp(u);
      const cd l = loop.L(w);
      if (std::abs(l.imag()) < 1e-3 * std::abs(l) && l.real() < 0) phase_at[k] = w;
    }
  });
  for (size_t k = 0; k < brackets.size(); ++k) {
    if (gain_at[k] != kNone) gain_roots.push_back(gain_at[k]);
    if (phase_at[k] != kNone) phase_roots.push_back(phase_at[k]);
  }

  for (double w : gain_roots) {
    const cd l = loop.L(w);
    GainCrossover g;
    g.freq_hz = w / (2.0 * kPi);
    g.phase_margin_deg = WrapDeg180(180.0 + std::arg(l) * 180.0 / kPi);
    const double pm360 = g.phase_margin_deg < 0 ? g.phase_margin_deg + 360.0 : g.phase_margin_deg;
    g.delay_margin_s = pm360 * kPi / 180.0 / w;
    res.gain_crossovers.push_back(g);
  }

  // Static phase crossover: L(0) finite, real and negative. Not with slow
  // poles set apart: L(0) then lies inside the slow cluster, set by the
  // trajectory dynamics (and, with their near-zero eigenvalues, by round-off:
  // the solve paths disagree on it), so the lowest crossing above the
  // cluster is the low-frequency margin.
  std::string static_note;
  if (res.open_loop_slow_poles > 0) {
    static_note = "No static (f = 0) margin: L(0) lies inside the slow-pole cluster. ";
  } else {
    try {
      const cd l0 = loop.L(0.0);
      if (l0.real() < 0.0) {
        res.phase_crossovers.push_back({0.0, -20.0 * std::log10(std::abs(l0.real()))});
      }
    } catch (const InputError&) {
      static_note = "L has a pole at s = 0 (integrator): |L(0)| is infinite. ";
    }
  }
  for (double w : phase_roots) {
    res.phase_crossovers.push_back({w / (2.0 * kPi), -20.0 * std::log10(std::abs(loop.L(w)))});
  }

  // --- Notes -----------------------------------------------------------------
  std::string note = static_note;
  if (std::isfinite(noise_from_w)) {
    note += "|L| is below " + Fmt(20.0 * std::log10(opt.magnitude_floor), 3) +
            " dB (round-off level) in parts of the range from " + Fmt(noise_from_w / (2 * kPi), 3) +
            " Hz; no crossing is searched there (a gain margin beyond that is infinite in "
            "practice). ";
  }
  if (budget_exhausted) {
    note += "The adaptive grid refinement stopped at its budget of " +
            std::to_string(opt.max_refinement_evaluations) +
            " evaluations; check the margins against a denser grid. ";
  }
  const std::string range =
      Fmt(w_lo / (2 * kPi), 3) + " to " + Fmt(w_hi / (2 * kPi), 3) + " Hz";
  if (res.gain_crossovers.empty()) {
    const bool above = !samples.empty() && std::abs(samples.front().l) > 1.0;
    note += std::string("No gain crossover: |L| stays ") + (above ? "above" : "below") +
            " 1 from " + range + ", the phase margin is infinite. ";
  }
  if (res.phase_crossovers.empty()) {
    note += "No phase crossover: the phase of L never reaches -180 deg (mod 360) from 0 to " +
            Fmt(w_hi / (2 * kPi), 3) + " Hz, the gain margin is infinite. ";
  }

  // --- Nyquist count -----------------------------------------------------------
  // Upper half of the contour; the lower half mirrors it (F(conj s) = conj F(s)),
  // so the counter-clockwise winding number is (arg change over the upper half) / pi.
  if (res.open_loop_slow_poles > 0 || res.closed_loop_slow_poles > 0) {
    note += std::to_string(res.closed_loop_slow_poles) + " closed-loop and " +
            std::to_string(res.open_loop_slow_poles) + " open-loop pole(s) slower than " +
            Fmt(slow_limit / (2 * kPi), 3) + " Hz (slow trajectory dynamics";
    if (res.closed_loop_slow_poles > 0)
      note += "; largest closed-loop real part " + Fmt(slow_cl_max_re, 3) + " rad/s";
    note += ") are left out of the verdict and the Nyquist count. ";
  }
  if (res.closed_loop_imaginary_axis_poles > 0) {
    res.nyquist_consistent = false;
    note += "The closed loop has " + std::to_string(res.closed_loop_imaginary_axis_poles) +
            " pole(s) within round-off of the imaginary axis (marginal: their side of the axis "
            "is not decided in double precision); the Nyquist count is not defined. ";
  } else {
    // Open-loop poles within round-off of the axis (not in P): at the
    // origin, and at +j w_k; the contour passes to their right.
    bool origin_pole = res.open_loop_slow_poles > 0 || res.closed_loop_slow_poles > 0;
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
    ArgTracker tracker(loop, opt.max_nyquist_evaluations);
    bool ok = true;
    double w_start = 0.0;
    if (origin_pole) {
      double r0 = radius(0.0);
      if (res.open_loop_slow_poles > 0 || res.closed_loop_slow_poles > 0) {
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
          const int steps = std::max(8, static_cast<int>(std::log10(b / a) * opt.points_per_decade));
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
    if (ok) {
      tracker.Close(cd(den, 0.0));
      const double winding_ccw = tracker.total() / kPi;
      res.nyquist_encirclements = -static_cast<int>(std::lround(winding_ccw));
      const bool integral = std::abs(winding_ccw - std::round(winding_ccw)) < 0.1;
      res.nyquist_consistent =
          integral && res.nyquist_encirclements ==
                          res.closed_loop_unstable_poles - res.open_loop_unstable_poles;
      if (!res.nyquist_consistent) {
        note += "Nyquist count inconsistent: L encircles -1 " +
                std::to_string(res.nyquist_encirclements) + " time(s) clockwise (winding " +
                Fmt(winding_ccw, 4) + "), but Z - P = " +
                std::to_string(res.closed_loop_unstable_poles) + " - " +
                std::to_string(res.open_loop_unstable_poles) +
                "; check the margins against a denser grid. ";
      }
    } else {
      res.nyquist_consistent = false;
      note += "Nyquist count failed: the contour met a pole of L or a zero of 1 + L. ";
    }
  }
  if (res.open_loop_imaginary_axis_poles > 0) {
    note += std::to_string(res.open_loop_imaginary_axis_poles) +
            " open-loop pole(s) within round-off of the imaginary axis are left out of P; the "
            "Nyquist contour passes to their right. ";
  }
  if (res.open_loop_unstable_poles > 0) {
    note += "The open loop has " + std::to_string(res.open_loop_unstable_poles) +
            " unstable pole(s): closed-loop stability needs " +
            std::to_string(res.open_loop_unstable_poles) +
            " counter-clockwise encirclement(s) of -1, and a gain change in either direction "
            "(see the negative gain margins) can destabilise the loop. ";
  }
  note += res.closed_loop_stable ? "Closed loop stable." : "Closed loop NOT stable.";
  res.note = note;
  res.evaluations = loop.evaluations();
  res.exact_evaluations = loop.exact_evaluations();
  return res;
}

std::vector<LoopMargins> ComputeLoopAtATimeMargins(const LinearModel& model,
                                                   const std::vector<int>& inputs,
                                                   const std::vector<int>& outputs, double sign,
                                                   MarginOptions options) {
  if (inputs.size() != outputs.size()) {
    throw std::invalid_argument("ComputeLoopAtATimeMargins: " + std::to_string(inputs.size()) +
                                " inputs but " + std::to_string(outputs.size()) + " outputs");
  }
  if (std::set<int>(inputs.begin(), inputs.end()).size() != inputs.size() ||
      std::set<int>(outputs.begin(), outputs.end()).size() != outputs.size()) {
    throw std::invalid_argument("ComputeLoopAtATimeMargins: an input or output is repeated");
  }
  std::vector<LoopMargins> out;
  for (size_t i = 0; i < inputs.size(); ++i) {
    std::vector<int> in_others, out_others;
    for (size_t j = 0; j < inputs.size(); ++j) {
      if (j == i) continue;
      in_others.push_back(inputs[j]);
      out_others.push_back(outputs[j]);
    }
    const LinearModel others_closed = CloseLoops(model, in_others, out_others, sign);
    MarginOptions channel_options = options;
    if (!in_others.empty()) channel_options.open_loop_eigen.reset();  // A changed
    LoopMargins m = ComputeLoopMargins(others_closed, inputs[i], outputs[i], sign, channel_options);
    if (inputs.size() > 1) m.note = "Other " + std::to_string(inputs.size() - 1) +
                                    " loop(s) closed. " + m.note;
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace lvlin
