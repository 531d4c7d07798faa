#include "analysis/disk_margins.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>

#include "analysis/eigen_decomposition.h"
#include "analysis/frequency_response.h"
#include "analysis/loop_response.h"
#include "analysis/pole_classification.h"
#include "lib/errors.h"
#include "lib/format_number.h"

namespace lvlin {

namespace {

using cd = std::complex<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();


// Unstable closed-loop poles as the margins count them (clearly right of
// the axis, analysis/pole_classification.h), poles with |l| < slow_limit set
// apart.
int UnstablePoles(const PoleClassification& poles, double slow_limit) {
  return poles.Count(PoleSide::kUnstable, slow_limit);
}

int SlowPoles(const Eigen::VectorXcd& poles, double slow_limit) {
  int count = 0;
  for (const cd& l : poles) count += std::abs(l) < slow_limit ? 1 : 0;
  return count;
}

// Step 1 of both searches: the open and nominal closed loops' poles, the
// closed loop's unstable count (slow poles apart) and whether either loop
// has slow poles (the search grid then starts above them).
struct NominalPoles {
  PoleClassification open, closed;
  int closed_unstable = 0;
  bool slow = false;
};

// The open loop's from `open_eig` when it carries eigenvalue conditions, the
// closed loop's from `closed` when given (checked against trace(A_cl)).
NominalPoles ClassifyNominal(const Eigen::MatrixXd& open_a, const EigenDecomposition* open_eig,
                             const Eigen::MatrixXd& closed_a, const PoleClassification* closed, double slow_limit,
                             const char* who) {
  NominalPoles p;
  if (open_eig) CheckEigenDecompositionOf(open_a, *open_eig, who);
  p.open = open_eig && open_eig->value_rcond.size() == open_eig->values.size() ? ClassifyPoles(*open_eig)
                                                                               : ClassifyPoles(open_a);
  if (closed) {
    // sum lambda_i = trace(A_cl) and sum lambda_i^2 = trace(A_cl^2), to
    // round-off: O(n^2), and a loop of the other sign fails the second as
    // soon as c A b != 0.
    const Eigen::VectorXcd values = closed->Values();
    const double n = static_cast<double>(closed_a.rows() + 1);
    const double scale = closed_a.rows() ? closed_a.cwiseAbs().colwise().sum().maxCoeff() : 0.0;
    const double trace_square = closed_a.cwiseProduct(closed_a.transpose()).sum();
    if (values.size() != closed_a.rows() ||
        !(std::abs(values.sum() - closed_a.trace()) <= 1e-8 * n * (scale + 1e-300)) ||
        !(std::abs(values.array().square().sum() - trace_square) <= 1e-8 * n * (scale * scale + 1e-300)))
      throw std::invalid_argument(std::string(who) + ": the closed-loop poles given are not those of the loop's A_cl");
    p.closed = *closed;
  } else {
    p.closed = ClassifyPoles(closed_a);
  }
  p.closed_unstable = UnstablePoles(p.closed, slow_limit);
  p.slow = SlowPoles(p.open.Values(), slow_limit) + SlowPoles(p.closed.Values(), slow_limit) > 0;
  return p;
}

// Brent's minimiser (Brent 1973, ch. 5, "localmin"): a minimum of f on
// [a, b] to within tol (absolute) around the interior starting point x.
// Returns the abscissa; fx_out receives f there.
double BrentMinimize(const std::function<double(double)>& f, double a, double b, double x, double fx,
                     double tol, double& fx_out) {
  const double c = 0.5 * (3.0 - std::sqrt(5.0));
  double v = x, w = x, fv = fx, fw = fx, d = 0.0, e = 0.0;
  for (int iter = 0; iter < 200; ++iter) {
    const double m = 0.5 * (a + b);
    const double tol1 = std::sqrt(std::numeric_limits<double>::epsilon()) * std::abs(x) + tol / 3.0;
    const double t2 = 2.0 * tol1;
    if (std::abs(x - m) <= t2 - 0.5 * (b - a)) break;
    double p = 0.0, q = 0.0, r = 0.0;
    if (std::abs(e) > tol1) {  // parabola through x, v, w
      r = (x - w) * (fx - fv);
      q = (x - v) * (fx - fw);
      p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p; else q = -q;
      r = e;
      e = d;
    }
    if (std::abs(p) < std::abs(0.5 * q * r) && p > q * (a - x) && p < q * (b - x)) {
      d = p / q;  // parabolic step
      const double u = x + d;
      if (u - a < t2 || b - u < t2) d = x < m ? tol1 : -tol1;
    } else {
      e = (x < m ? b : a) - x;  // golden-section step
      d = c * e;
    }
    const double u = x + (std::abs(d) >= tol1 ? d : (d > 0 ? tol1 : -tol1));
    const double fu = f(u);
    if (fu <= fx) {
      if (u < x) b = x; else a = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      if (u < x) a = u; else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  fx_out = fx;
  return x;
}

// sigma_max of D M D^-1, D = diag(exp(x)) (x of length k, x(0) = 0).
double ScaledNorm(const Eigen::MatrixXcd& m, const Eigen::VectorXd& x) {
  const Eigen::Index k = m.rows();
  Eigen::MatrixXcd n(k, k);
  for (Eigen::Index i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < k; ++j) n(i, j) = m(i, j) * std::exp(x(i) - x(j));
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(n);
  return svd.singularValues()(0);
}

// Osborne's balancing of |M| in ln d: equal off-diagonal row and column
// 2-norms of D M D^-1 (a cheap, usually close, start for the minimisation).
// Scalings are clamped to |ln d| <= 40: a reducible M balances at infinity.
Eigen::VectorXd OsborneStart(const Eigen::MatrixXcd& m) {
  const Eigen::Index k = m.rows();
  const Eigen::MatrixXd a = m.cwiseAbs2();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(k);
  for (int sweep = 0; sweep < 100; ++sweep) {
    double change = 0.0;
    for (Eigen::Index i = 0; i < k; ++i) {
      double row = 0.0, col = 0.0;
      for (Eigen::Index j = 0; j < k; ++j) {
        if (j == i) continue;
        row += a(i, j) * std::exp(2.0 * (x(i) - x(j)));
        col += a(j, i) * std::exp(2.0 * (x(j) - x(i)));
      }
      if (!(row > 0.0) || !(col > 0.0)) continue;
      const double step = 0.25 * std::log(col / row);
      x(i) = std::clamp(x(i) + step, -40.0, 40.0);
      change = std::max(change, std::abs(step));
    }
    if (change < 1e-6) break;
  }
  return (x.array() - x(0)).matrix();
}

// Nelder-Mead on f over R^dim from x0 with initial step `step`; standard
// coefficients (reflection 1, expansion 2, contraction 1/2, shrink 1/2).
Eigen::VectorXd NelderMead(const std::function<double(const Eigen::VectorXd&)>& f, Eigen::VectorXd x0,
                           double step, int max_evaluations, double rel_tol, double& f_best, long& evals) {
  const Eigen::Index dim = x0.size();
  std::vector<Eigen::VectorXd> pts(dim + 1, x0);
  std::vector<double> fs(dim + 1);
  for (Eigen::Index i = 0; i < dim; ++i) pts[i + 1](i) += step;
  for (Eigen::Index i = 0; i <= dim; ++i) {
    fs[i] = f(pts[i]);
    ++evals;
  }
  int used = static_cast<int>(dim) + 1;
  std::vector<Eigen::Index> order(dim + 1);
  while (used < max_evaluations) {
    for (Eigen::Index i = 0; i <= dim; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return fs[a] < fs[b]; });
    const Eigen::Index best = order.front(), worst = order.back(), second = order[dim - 1];
    double spread = 0.0;
    for (Eigen::Index i = 0; i <= dim; ++i) spread = std::max(spread, (pts[i] - pts[best]).cwiseAbs().maxCoeff());
    if (fs[worst] - fs[best] <= rel_tol * std::abs(fs[best]) && spread < 1e-9) break;
    if (spread < 1e-13) break;
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(dim);
    for (Eigen::Index i = 0; i <= dim; ++i)
      if (i != worst) centroid += pts[i];
    centroid /= static_cast<double>(dim);
    auto eval = [&](const Eigen::VectorXd& p) {
      ++evals;
      ++used;
      return f(p);
    };
    const Eigen::VectorXd xr = centroid + (centroid - pts[worst]);
    const double fr = eval(xr);
    if (fr < fs[best]) {
      const Eigen::VectorXd xe = centroid + 2.0 * (centroid - pts[worst]);
      const double fe = eval(xe);
      if (fe < fr) {
        pts[worst] = xe;
        fs[worst] = fe;
      } else {
        pts[worst] = xr;
        fs[worst] = fr;
      }
    } else if (fr < fs[second]) {
      pts[worst] = xr;
      fs[worst] = fr;
    } else {
      const bool outside = fr < fs[worst];
      const Eigen::VectorXd xc = outside ? Eigen::VectorXd(centroid + 0.5 * (xr - centroid))
                                         : Eigen::VectorXd(centroid + 0.5 * (pts[worst] - centroid));
      const double fc = eval(xc);
      if (fc < (outside ? fr : fs[worst])) {
        pts[worst] = xc;
        fs[worst] = fc;
      } else {
        for (Eigen::Index i = 0; i <= dim; ++i) {
          if (i == best) continue;
          pts[i] = pts[best] + 0.5 * (pts[i] - pts[best]);
          fs[i] = eval(pts[i]);
        }
      }
    }
  }
  const auto it = std::min_element(fs.begin(), fs.end());
  f_best = *it;
  return pts[static_cast<size_t>(it - fs.begin())];
}

// The peak function sampled on the grid, refined, and its maximum.
struct Peak {
  double value = 0.0;  // the maximum found
  double w = 0.0;      // rad/s, where
  bool at_end = false;
};

struct Point {
  double w;
  double v;
};

// Steps 2 and 3 of the method for one scalar function f(w) >= 0 (NaN where
// it cannot be evaluated, e.g. at a pole of L on the axis: such points are
// dropped). `extra` holds w = 0 when it is to be included.
Peak FindPeak(const std::function<double(double)>& f, const std::vector<double>& grid, bool include_zero,
              const DiskMarginOptions& opt) {
  std::vector<Point> pts;
  auto add = [&](double w) {
    const double v = f(w);
    if (std::isfinite(v)) pts.push_back({w, v});
  };
  if (include_zero) add(0.0);
  for (double w : grid) add(w);
  // Adaptive bisection where the function changes by more than the gain step.
  long budget = opt.search.max_refinement_evaluations;
  const double max_ratio = std::pow(10.0, opt.search.max_gain_step_db / 20.0);
  for (int depth = 0; depth < opt.search.max_bisection_depth && budget > 0; ++depth) {
    std::vector<Point> next;
    next.reserve(2 * pts.size());
    bool added = false;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (i > 0 && pts[i - 1].w > 0.0 && budget > 0) {
        const Point &a = pts[i - 1], &b = pts[i];
        const double hi = std::max(a.v, b.v), lo = std::min(a.v, b.v);
        if (b.w / a.w - 1.0 >= 1e-12 && hi > lo * max_ratio) {
          --budget;
          const double wm = std::sqrt(a.w * b.w), vm = f(wm);
          if (std::isfinite(vm)) {
            next.push_back({wm, vm});
            added = true;
          }
        }
      }
      next.push_back(pts[i]);
    }
    pts.swap(next);
    if (!added) break;
  }
  Peak peak;
  if (pts.empty()) return peak;
  double grid_max = 0.0;
  for (const Point& p : pts) grid_max = std::max(grid_max, p.v);
  size_t best = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts[i].v > pts[best].v) best = i;
  peak.value = pts[best].v;
  peak.w = pts[best].w;
  // Local maxima above refine_fraction of the largest, largest first, at most 64.
  std::vector<size_t> maxima;
  for (size_t i = 1; i + 1 < pts.size(); ++i)
    if (pts[i].v >= pts[i - 1].v && pts[i].v >= pts[i + 1].v && pts[i].v >= opt.refine_fraction * grid_max)
      maxima.push_back(i);
  std::sort(maxima.begin(), maxima.end(), [&](size_t a, size_t b) { return pts[a].v > pts[b].v; });
  if (maxima.size() > 64) maxima.resize(64);
  const double tol = opt.rel_tol_freq;
  auto neg_log = [&](double u) {
    const double v = f(std::exp(u));
    return std::isfinite(v) && v > 0 ? -std::log(v) : kInf;
  };
  for (size_t i : maxima) {
    if (!(pts[i].v > 0.0)) continue;
    double fx = 0.0;
    const double w_left = pts[i - 1].w > 0.0 ? pts[i - 1].w : 0.5 * pts[i].w;  // w = 0 is no ln w
    const double u = BrentMinimize(neg_log, std::log(w_left), std::log(pts[i + 1].w), std::log(pts[i].w),
                                   -std::log(pts[i].v), tol, fx);
    const double v = std::exp(-fx);
    if (v > peak.value) {
      peak.value = v;
      peak.w = std::exp(u);
    }
  }
  const double w_first = pts.front().w, w_last = pts.back().w;
  // At an end of the band when the largest value is at the first or last
  // sample and the function still rises towards it (w = 0 is no band end).
  peak.at_end = (peak.w == w_last && pts.size() > 1 && pts.back().v >= pts[pts.size() - 2].v) ||
                (peak.w == w_first && w_first > 0.0 && pts.size() > 1 && pts.front().v >= pts[1].v);
  return peak;
}

void RequireValid(const DiskMarginOptions& options, const char* where) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw std::invalid_argument(std::string(where) + ": " + problem);
}

// The grid of step 2: the margins' grid densified around the open- and the
// closed-loop eigenvalues.
MarginSearchGrid DiskGrid(const Eigen::MatrixXd& a, const PoleClassification& open_loop,
                          const PoleClassification& closed_loop, double bc, const MarginOptions& search) {
  std::vector<ClassifiedPole> both = open_loop.poles;
  both.insert(both.end(), closed_loop.poles.begin(), closed_loop.poles.end());
  return MakeMarginSearchGrid(a, both, bc, search);
}

std::string BandEndNote(const Peak& peak, const MarginSearchGrid& grid) {
  if (!peak.at_end) return "";
  const bool low = peak.w <= grid.min_freq_rad_s * (1 + 1e-12);
  return std::string("The peak is at the ") + (low ? "lower" : "upper") + " end of the band searched (" +
         FormatNumber(grid.min_freq_rad_s / (2 * std::numbers::pi)) + " to " +
         FormatNumber(grid.max_freq_rad_s / (2 * std::numbers::pi)) +
         " Hz) and still rising: the margin may be smaller outside it. ";
}

DiskMargin Unstable() {
  DiskMargin m;
  m.peak = kInf;
  return m;
}

}  // namespace

std::string DiskMarginOptions::Validate() const {
  if (!std::isfinite(skew)) return "skew must be finite, got " + FormatNumber(skew);
  if (!(skew >= -1.0 && skew <= 1.0)) return "skew must be in [-1, 1], got " + FormatNumber(skew);
  if (!(rel_tol_freq > 0.0 && rel_tol_freq <= 0.1)) return "rel_tol_freq must be in (0, 0.1], got " + FormatNumber(rel_tol_freq);
  if (!(refine_fraction > 0.0 && refine_fraction <= 1.0))
    return "refine_fraction must be in (0, 1], got " + FormatNumber(refine_fraction);
  if (dscaling_max_restarts < 1) return "dscaling_max_restarts must be >= 1, got " + std::to_string(dscaling_max_restarts);
  if (dscaling_max_evaluations < 10)
    return "dscaling_max_evaluations must be >= 10, got " + std::to_string(dscaling_max_evaluations);
  if (!(dscaling_rel_tol > 0.0 && dscaling_rel_tol <= 1e-3))
    return "dscaling_rel_tol must be in (0, 1e-3], got " + FormatNumber(dscaling_rel_tol);
  return "";
}

std::string ToString(DiskMarginStatus status) {
  return status == DiskMarginStatus::kComputed ? "computed" : "closed loop unstable";
}

DiskMargin DiskMarginFromAlpha(double alpha, double skew) {
  if (!(alpha >= 0.0)) throw std::invalid_argument("DiskMarginFromAlpha: alpha must be >= 0, got " + FormatNumber(alpha));
  if (!(skew >= -1.0 && skew <= 1.0))
    throw std::invalid_argument("DiskMarginFromAlpha: skew must be in [-1, 1], got " + FormatNumber(skew));
  const double a = 0.5 * (1.0 - skew), b = 0.5 * (1.0 + skew);
  DiskMargin m;
  m.alpha = alpha;
  m.peak = alpha > 0 ? 1.0 / alpha : kInf;
  const double gamma_min = std::max(0.0, (1.0 - alpha * a) / (1.0 + alpha * b));
  const double gamma_max = alpha * b >= 1.0 ? kInf : (1.0 + alpha * a) / (1.0 - alpha * b);
  m.gain_margin_lower_db = gamma_min > 0.0 ? 20.0 * std::log10(gamma_min) : -kInf;
  m.gain_margin_upper_db = std::isfinite(gamma_max) ? 20.0 * std::log10(gamma_max) : kInf;
  const double s = alpha / std::sqrt(4.0 + alpha * alpha * (1.0 - skew * skew));
  m.phase_margin_deg = 2.0 * std::asin(std::min(1.0, s)) * 180.0 / std::numbers::pi;
  return m;
}

LoopDiskMargin ComputeLoopDiskMargin(const LinearModel& model, int input, int output, double sign,
                                     const DiskMarginOptions& opt) {
  RequireValid(opt, "ComputeLoopDiskMargin");
  if (sign != 1.0 && sign != -1.0) throw InputError("the loop sign must be +1 or -1, got " + FormatNumber(sign));
  if (input < 0 || input >= model.num_inputs() || output < 0 || output >= model.num_outputs()) {
    throw std::out_of_range("ComputeLoopDiskMargin: pair (input " + std::to_string(input) + ", output " +
                            std::to_string(output) + ") out of range");
  }
  LoopDiskMargin res;
  res.input = model.InputName(input);
  res.output = model.OutputName(output);
  res.skew = opt.skew;

  const LinearModel siso = LoopModel(model, input, output);
  // Step 1: the nominal closed loop (CloseLoops throws if not well posed).
  const LinearModel closed = CloseLoops(siso, {0}, {0}, sign);
  const NominalPoles poles = ClassifyNominal(siso.A, opt.search.open_loop_eigen.get(), closed.A, opt.closed_loop.get(),
                                             std::max(0.0, opt.search.slow_pole_limit_rad_s), "ComputeLoopDiskMargin");
  res.closed_loop_unstable_poles = poles.closed_unstable;
  if (res.closed_loop_unstable_poles > 0) {
    res.status = DiskMarginStatus::kClosedLoopUnstable;
    res.margin = Unstable();
    res.note = "The closed loop has " + std::to_string(res.closed_loop_unstable_poles) +
               " unstable pole(s): no disk margin.";
    return res;
  }
  // Steps 2 and 3 on the loop's scan form (analysis/loop_response.h); the
  // peak's value from the exact response at the frequency found.
  LoopResponse loop(siso, 0, 0, sign, {.method = opt.search.frequency_response_method});
  loop.ChooseScanForm(opt.search.open_loop_eigen.get(), ScanOptionsOf(opt.search));
  const double shift = 0.5 * (opt.skew - 1.0);
  auto disk = [&](cd l) { return std::abs(1.0 / (1.0 + l) + shift); };
  auto f = [&](double w) {
    const std::optional<cd> l = loop.TryScan(w);
    return l ? disk(*l) : std::numeric_limits<double>::quiet_NaN();  // NaN: a pole of L on the axis
  };
  const MarginSearchGrid grid = DiskGrid(siso.A, poles.open, poles.closed, siso.B.norm() * siso.C.norm(), opt.search);
  const bool slow = poles.slow;
  Peak peak = FindPeak(f, grid.freq_rad_s, !slow, opt);
  if (loop.scan_form() != LoopScanForm::kExact && peak.value > 0) {
    // The exact peak: Brent on the exact response within the scan's
    // possible offset of the maximum, 10 sqrt(scan error) in ln w.
    auto exact = [&](double w) {
      const std::optional<cd> l = loop.TryL(w);
      return l ? disk(*l) : std::numeric_limits<double>::quiet_NaN();  // NaN: a pole of L exactly there
    };
    const double v0 = exact(peak.w);
    if (std::isfinite(v0) && v0 > 0) {
      peak.value = v0;
      if (peak.w > 0) {
        auto neg_log = [&](double u) {
          const double v = exact(std::exp(u));
          return std::isfinite(v) && v > 0 ? -std::log(v) : kInf;
        };
        const double h = std::max(1e-6, 10.0 * std::sqrt(loop.scan_error())), u0 = std::log(peak.w);
        double fx = 0.0;
        const double u = BrentMinimize(neg_log, u0 - h, u0 + h, u0, -std::log(v0), opt.rel_tol_freq, fx);
        if (std::exp(-fx) > peak.value) {
          peak.value = std::exp(-fx);
          peak.w = std::exp(u);
        }
      }
    }
  }
  res.evaluations = loop.evaluations();
  res.margin = DiskMarginFromAlpha(peak.value > 0 ? 1.0 / peak.value : kInf, opt.skew);
  res.margin.peak = peak.value;
  res.margin.freq_hz = peak.w / (2 * std::numbers::pi);
  res.peak_at_band_end = peak.at_end;
  res.note = BandEndNote(peak, grid);
  if (slow) res.note += "Slow poles set apart: w = 0 is not searched. ";
  if (!res.note.empty() && res.note.back() == ' ') res.note.pop_back();
  return res;
}

MultiLoopDiskMargin ComputeMultiLoopDiskMargin(const LinearModel& model, const std::vector<int>& inputs,
                                               const std::vector<int>& outputs, double sign,
                                               const DiskMarginOptions& opt) {
  RequireValid(opt, "ComputeMultiLoopDiskMargin");
  if (sign != 1.0 && sign != -1.0) throw InputError("the loop sign must be +1 or -1, got " + FormatNumber(sign));
  if (inputs.size() != outputs.size()) {
    throw std::invalid_argument("ComputeMultiLoopDiskMargin: " + std::to_string(inputs.size()) +
                                " inputs but " + std::to_string(outputs.size()) + " outputs");
  }
  if (inputs.empty()) throw std::invalid_argument("ComputeMultiLoopDiskMargin: no loop");
  if (std::set<int>(inputs.begin(), inputs.end()).size() != inputs.size() ||
      std::set<int>(outputs.begin(), outputs.end()).size() != outputs.size()) {
    throw std::invalid_argument("ComputeMultiLoopDiskMargin: an input or output is repeated");
  }
  const int k = static_cast<int>(inputs.size());
  for (int i = 0; i < k; ++i) {
    if (inputs[i] < 0 || inputs[i] >= model.num_inputs() || outputs[i] < 0 || outputs[i] >= model.num_outputs()) {
      throw std::out_of_range("ComputeMultiLoopDiskMargin: pair (input " + std::to_string(inputs[i]) +
                              ", output " + std::to_string(outputs[i]) + ") out of range");
    }
  }
  MultiLoopDiskMargin res;
  res.skew = opt.skew;
  res.bound_is_exact = k <= 3;
  LinearModel sub;
  sub.A = model.A;
  sub.B.resize(model.num_states(), k);
  sub.C.resize(k, model.num_states());
  sub.D.resize(k, k);
  for (int i = 0; i < k; ++i) {
    res.inputs.push_back(model.InputName(inputs[i]));
    res.outputs.push_back(model.OutputName(outputs[i]));
    sub.B.col(i) = model.B.col(inputs[i]);
    sub.C.row(i) = model.C.row(outputs[i]);
    for (int j = 0; j < k; ++j) sub.D(i, j) = model.D(outputs[i], inputs[j]);
  }
  sub.input_names = res.inputs;
  sub.output_names = res.outputs;
  std::vector<int> all(k);
  for (int i = 0; i < k; ++i) all[i] = i;
  const LinearModel closed = CloseLoops(sub, all, all, sign);
  const NominalPoles poles = ClassifyNominal(sub.A, opt.search.open_loop_eigen.get(), closed.A, nullptr,
                                             std::max(0.0, opt.search.slow_pole_limit_rad_s),
                                             "ComputeMultiLoopDiskMargin");
  res.closed_loop_unstable_poles = poles.closed_unstable;
  if (res.closed_loop_unstable_poles > 0) {
    res.status = DiskMarginStatus::kClosedLoopUnstable;
    res.simultaneous = Unstable();
    res.loop_at_a_time.assign(k, Unstable());
    res.note = "The closed loop (all " + std::to_string(k) + " loops closed) has " +
               std::to_string(res.closed_loop_unstable_poles) + " unstable pole(s): no disk margin.";
    return res;
  }
  const FrequencyResponseEvaluator eval(sub, {.method = opt.search.frequency_response_method});
  const double shift = 0.5 * (opt.skew - 1.0);
  const Eigen::MatrixXcd eye = Eigen::MatrixXcd::Identity(k, k);
  // M(jw) = (I + L)^{-1} + shift I; false at a pole of L on the axis. The
  // k + 1 peak searches share the grid, so each M is computed once.
  std::map<double, Eigen::MatrixXcd> cache;
  auto m_at = [&](double w, Eigen::MatrixXcd& m) {
    if (const auto it = cache.find(w); it != cache.end()) {
      m = it->second;
      return m.size() > 0;
    }
    ++res.evaluations;
    const std::optional<Eigen::MatrixXcd> g = eval.TryEvaluateInputsAt(all, {0.0, w});
    if (g) {
      m = (eye + sign * *g).partialPivLu().solve(eye) + shift * eye;
      if (!m.allFinite()) m.resize(0, 0);
    } else {
      m.resize(0, 0);  // a pole of L on the axis
    }
    cache.emplace(w, m);
    return m.size() > 0;
  };
  const MarginSearchGrid grid = DiskGrid(sub.A, poles.open, poles.closed, sub.B.norm() * sub.C.norm(), opt.search);
  const bool slow = poles.slow;
  const auto mu = [&](double w) {
    Eigen::MatrixXcd m;
    if (!m_at(w, m)) return std::numeric_limits<double>::quiet_NaN();
    return DiagonalMuUpperBound(m, opt).upper;
  };
  const Peak peak = FindPeak(mu, grid.freq_rad_s, !slow, opt);
  res.simultaneous = DiskMarginFromAlpha(peak.value > 0 ? 1.0 / peak.value : kInf, opt.skew);
  res.simultaneous.peak = peak.value;
  res.simultaneous.freq_hz = peak.w / (2 * std::numbers::pi);
  res.peak_at_band_end = peak.at_end;
  res.note = BandEndNote(peak, grid);
  for (int i = 0; i < k; ++i) {
    const auto diag = [&, i](double w) {
      Eigen::MatrixXcd m;
      if (!m_at(w, m)) return std::numeric_limits<double>::quiet_NaN();
      return std::abs(m(i, i));
    };
    const Peak p = FindPeak(diag, grid.freq_rad_s, !slow, opt);
    DiskMargin dm = DiskMarginFromAlpha(p.value > 0 ? 1.0 / p.value : kInf, opt.skew);
    dm.peak = p.value;
    dm.freq_hz = p.w / (2 * std::numbers::pi);
    res.loop_at_a_time.push_back(dm);
  }
  if (!res.bound_is_exact)
    res.note += "With " + std::to_string(k) +
                " loops the D-scaled bound may exceed mu: the simultaneous margin is guaranteed but may be "
                "conservative. ";
  if (slow) res.note += "Slow poles set apart: w = 0 is not searched. ";
  if (!res.note.empty() && res.note.back() == ' ') res.note.pop_back();
  return res;
}

MuBound DiagonalMuUpperBound(const Eigen::MatrixXcd& m, const DiskMarginOptions& opt) {
  if (m.rows() != m.cols() || m.rows() == 0)
    throw std::invalid_argument("DiagonalMuUpperBound: M must be square and non-empty, got " +
                                std::to_string(m.rows()) + " x " + std::to_string(m.cols()));
  const Eigen::Index k = m.rows();
  MuBound r;
  r.lower = m.diagonal().cwiseAbs().maxCoeff();
  r.d = Eigen::VectorXd::Ones(k);
  if (k == 1) {
    r.upper = std::abs(m(0, 0));
    return r;
  }
  const Eigen::VectorXd x0 = OsborneStart(m);
  // f over the free scalings ln d_2 .. ln d_k (ln d_1 = 0).
  auto full = [k](const Eigen::VectorXd& y) {
    Eigen::VectorXd x(k);
    x(0) = 0.0;
    x.tail(k - 1) = y;
    return x;
  };
  // ln d clamped to +-kMaxLogScale: a reducible M (a triangular one) has its
  // infimum at D -> 0 or infinity, where e^{+-40} already suppresses the
  // coupling far below round-off.
  constexpr double kMaxLogScale = 40.0;
  auto f = [&](const Eigen::VectorXd& y) {
    ++r.evaluations;
    return ScaledNorm(m, full(y.cwiseMax(-kMaxLogScale).cwiseMin(kMaxLogScale)));
  };
  Eigen::VectorXd y = x0.tail(k - 1);
  double fy = f(y);
  {
    const double f_one = f(Eigen::VectorXd::Zero(k - 1));  // D = I: sigma_max(M)
    if (f_one < fy) {
      y.setZero();
      fy = f_one;
    }
  }
  if (k == 2) {
    // Convex in t = ln d_2: bracket the minimum by doubling steps, then Brent.
    auto g = [&](double t) { return f(Eigen::VectorXd::Constant(1, t)); };
    double t = y(0), ft = fy, step = 1.0;
    double lo = t - step, hi = t + step;
    double flo = g(lo), fhi = g(hi);
    for (int i = 0; i < 60 && flo < ft && lo > -kMaxLogScale; ++i) {  // the minimum is further left
      hi = t;
      fhi = ft;
      t = lo;
      ft = flo;
      step *= 2;
      lo = t - step;
      flo = g(lo);
    }
    for (int i = 0; i < 60 && fhi < ft && hi < kMaxLogScale; ++i) {  // further right
      lo = t;
      flo = ft;
      t = hi;
      ft = fhi;
      step *= 2;
      hi = t + step;
      fhi = g(hi);
    }
    double fmin = ft;
    const double tmin = BrentMinimize(g, lo, hi, t, ft, 1e-12, fmin);
    r.upper = fmin;
    r.d(1) = std::exp(std::clamp(tmin, -kMaxLogScale, kMaxLogScale));
    return r;
  }
  double best = fy;
  for (int restart = 0; restart < opt.dscaling_max_restarts; ++restart) {
    double fb = best;
    long unused = 0;  // f counts its own evaluations
    const Eigen::VectorXd yb =
        NelderMead(f, y, restart == 0 ? 0.5 : 0.05, opt.dscaling_max_evaluations, opt.dscaling_rel_tol, fb, unused);
    const bool improved = fb < best * (1.0 - opt.dscaling_rel_tol);
    if (fb < best) {
      best = fb;
      y = yb;
    }
    if (!improved && restart > 0) break;
  }
  r.upper = best;
  r.d.tail(k - 1) = y.cwiseMax(-kMaxLogScale).cwiseMin(kMaxLogScale).array().exp().matrix();
  return r;
}

}  // namespace lvlin
