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
#include "analysis/margin_steps.h"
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

std::string Fmt(double x, int digits = 6) { return FormatNumber(x, digits); }


double WrapDeg180(double deg) {  // into (-180, 180]
  double r = std::remainder(deg, 360.0);
  if (r <= -180.0) r += 360.0;
  return r;
}

// The crossover records of the refined frequencies, with the static phase
// crossover first: L(0) finite, real and negative. Not with slow poles set
// apart: L(0) then lies inside the slow cluster, set by the trajectory
// dynamics (and, with their near-zero eigenvalues, by round-off: the solve
// paths disagree on it), so the lowest crossing above the cluster is the
// low-frequency margin. Returns the note's sentence on the static margin
// ("" when there is nothing to say).
std::string AddCrossovers(const LoopResponse& loop, const margin_steps::CrossingFrequencies& roots,
                          LoopMargins* margins) {
  LoopMargins& res = *margins;
  for (size_t i = 0; i < roots.gain_rad_s.size(); ++i) {
    const double w = roots.gain_rad_s[i];
    const cd l = roots.gain_l[i];
    GainCrossover g;
    g.freq_hz = w / (2.0 * kPi);
    g.phase_margin_deg = WrapDeg180(180.0 + std::arg(l) * 180.0 / kPi);
    const double pm360 = g.phase_margin_deg < 0 ? g.phase_margin_deg + 360.0 : g.phase_margin_deg;
    g.delay_margin_s = pm360 * kPi / 180.0 / w;
    res.gain_crossovers.push_back(g);
  }
  std::string static_note;
  if (res.open_loop_slow_poles > 0) {
    static_note = "No static (f = 0) margin: L(0) lies inside the slow-pole cluster. ";
  } else {
    const std::optional<cd> l0 = loop.TryL(0.0);
    if (!l0) {
      static_note = "L has a pole at s = 0 (integrator): |L(0)| is infinite. ";
    } else if (l0->real() < 0.0) {
      res.phase_crossovers.push_back({0.0, -20.0 * std::log10(std::abs(l0->real()))});
    }
  }
  for (size_t i = 0; i < roots.phase_rad_s.size(); ++i) {
    res.phase_crossovers.push_back({roots.phase_rad_s[i] / (2.0 * kPi), -20.0 * std::log10(std::abs(roots.phase_l[i]))});
  }
  return static_note;
}

// The note's sentences on the search itself: the round-off band left out,
// the refinement budget, and a loop without gain or phase crossover.
std::string SearchNotes(const LoopMargins& res, const std::vector<margin_steps::LoopSample>& samples,
                        const margin_steps::CrossingBrackets& brackets, bool budget_exhausted, double w_lo,
                        double w_hi, const MarginOptions& opt) {
  std::string note;
  if (std::isfinite(brackets.noise_from_rad_s)) {
    note += "|L| is below " + Fmt(20.0 * std::log10(opt.magnitude_floor), 3) +
            " dB (round-off level) in parts of the range from " + Fmt(brackets.noise_from_rad_s / (2 * kPi), 3) +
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
  return note;
}

// Step 5 and its verdict: the Nyquist count N against Z - P (not defined
// when a closed-loop pole is within round-off of the axis). Sets
// nyquist_encirclements and nyquist_consistent; returns the note's sentence
// when the count is undefined, inconsistent or failed.
std::string NyquistCheck(const LoopResponse& loop, const PoleClassification& olc, const PoleClassification& clc,
                         const Eigen::VectorXcd& ol, const Eigen::VectorXcd& cl, double slow_limit, double w_lo,
                         double w_hi, double den, const MarginOptions& opt, LoopMargins* margins) {
  LoopMargins& res = *margins;
  std::string note;
  if (res.closed_loop_imaginary_axis_poles > 0) {
    res.nyquist_consistent = false;
    note += "The closed loop has " + std::to_string(res.closed_loop_imaginary_axis_poles) +
            " pole(s) within round-off of the imaginary axis (marginal: their side of the axis "
            "is not decided in double precision); the Nyquist count is not defined. ";
  } else {
    // Step 5.
    margin_steps::NyquistContourSpec contour;
    contour.open_loop = &olc;
    contour.closed_loop = &clc;
    contour.open_loop_values = ol;
    contour.closed_loop_values = cl;
    contour.slow_limit_rad_s = slow_limit;
    contour.slow_poles = res.open_loop_slow_poles > 0 || res.closed_loop_slow_poles > 0;
    contour.w_lo = w_lo;
    contour.w_hi = w_hi;
    contour.one_plus_d = den;
    contour.points_per_decade = opt.points_per_decade;
    contour.max_evaluations = opt.max_nyquist_evaluations;
    const margin_steps::NyquistCount count = margin_steps::CountNyquistEncirclements(loop, contour);
    if (count.counted) {
      const double winding_ccw = count.winding_ccw;
      res.nyquist_encirclements = count.encirclements;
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
  return note;
}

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
               [&] {
                 return "min_freq_rad_s (" + FormatNumber(min_freq_rad_s) + ") must be below max_freq_rad_s (" +
                        FormatNumber(max_freq_rad_s) + ")";
               })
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
  res.closed_loop_classification = std::make_shared<const PoleClassification>(ClassifyPoles(a_cl));
  const PoleClassification& clc = *res.closed_loop_classification;
  const Eigen::VectorXcd cl = clc.Values();
  res.closed_loop_poles.assign(cl.data(), cl.data() + cl.size());
  const double slow_limit = std::max(0.0, opt.slow_pole_limit_rad_s);
  const double slow_cl_max_re = margin_steps::CountLoopPoles(olc, clc, slow_limit, &res);

  // --- Frequency grid ------------------------------------------------------
  const double bc = siso.B.norm() * siso.C.norm();
  const MarginSearchGrid search = MakeMarginSearchGrid(model.A, olc.poles, bc, opt);
  const double w_lo = search.min_freq_rad_s, w_hi = search.max_freq_rad_s;
  const std::vector<double>& grid = search.freq_rad_s;

  // Steps 1 and 2: the scan, refined where L moves fast, and its brackets.
  std::vector<margin_steps::LoopSample> samples = margin_steps::ScanLoop(loop, grid, opt.threads);
  const bool budget_exhausted = margin_steps::RefineScan(loop, samples, opt);
  const margin_steps::CrossingBrackets brackets = margin_steps::FindCrossingBrackets(samples, opt.magnitude_floor);

  // Step 3: each bracket to its crossing on the exact response.
  const margin_steps::CrossingFrequencies roots =
      margin_steps::RefineCrossings(loop, samples, brackets.after, opt.rel_tol_freq, opt.threads);

  const std::string static_note = AddCrossovers(loop, roots, &res);
  std::string note = static_note + SearchNotes(res, samples, brackets, budget_exhausted, w_lo, w_hi, opt);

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
  note += NyquistCheck(loop, olc, clc, ol, cl, slow_limit, w_lo, w_hi, den, opt, &res);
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
