#include "linearize/trim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "lib/closest_names.h"
#include "lib/format_number.h"
#include "lib/option_check.h"
#include "linearize/linearize.h"

namespace lvlin {
namespace {

std::string Num(double v) { return FormatNumber(v, 6); }

InputLocation KeyAt(const InputLocation& where, const std::string& key) {
  InputLocation at = where;
  at.key = where.key.empty() ? key : where.key + "." + key;
  return at;
}

// |z_c| of each free variable in units of its scale, at least 1: a vector
// state coordinate's value, 1 for a manifold (attitude) coordinate, a
// signal's used value.
Eigen::VectorXd FreeMagnitudes(const TangentSpaceModel& m, const OperatingPoint& pt, const std::vector<int>& free_states,
                               const Eigen::VectorXd& zscale, int nsig) {
  const int nfs = static_cast<int>(free_states.size());
  Eigen::VectorXd z = Eigen::VectorXd::Ones(nfs + nsig);
  const std::vector<int>& vs = m.vector_state_of_tangent();
  for (int c = 0; c < nfs; ++c) {
    const int v = vs[static_cast<std::size_t>(free_states[static_cast<std::size_t>(c)])];
    if (v >= 0) z[c] = std::max(1.0, std::abs(pt.x[v]) / zscale[c]);
  }
  for (int c = 0; c < nsig; ++c) z[nfs + c] = std::max(1.0, std::abs(m.u0()[c]) / zscale[nfs + c]);
  return z;
}

// The acceptance threshold of each scaled residual r_i: the tolerance, or
// its round-off floor when that is larger,
//     floor_i = TrimOptions::roundoff_factor * max(eps sum_c |dr_i/dz_c| |z_c|, noise_i),
// the larger of the change of r_i that rounding every free variable z_c
// (scaled, |z_c| >= 1) to double precision causes and the evaluation noise
// of r_i measured at the iterate (r at a few-ulp move of every free
// variable, less the Jacobian's linear prediction): no iterate can do
// better than that, so a residual below it is as trimmed as the plant's
// evaluation allows.
Eigen::VectorXd RoundoffAcceptance(const Eigen::MatrixXd& Js, const Eigen::VectorXd& z, const Eigen::VectorXd& noise,
                                   const TrimOptions& options) {
  const double eps = std::numeric_limits<double>::epsilon();
  const Eigen::VectorXd floor = options.roundoff_factor * (eps * (Js.cwiseAbs() * z)).cwiseMax(noise);
  return floor.cwiseMax(options.tolerance);
}

// Noise probes of the residuals per iteration, each moving every free
// variable by kNoiseUlps units of its last place (alternating signs).
constexpr int kNoiseProbes = 3;
constexpr double kNoiseUlps = 4.0;

}  // namespace

int ResolveTangent(const System& system, const std::string& name, const InputLocation& where) {
  const auto& specs = system.tangent_specs();
  std::vector<std::string> names;
  for (size_t i = 0; i < specs.size(); ++i) {
    if (specs[i].name == name) return static_cast<int>(i);
    names.push_back(specs[i].name);
  }
  throw InputError(where, "unknown state '" + name + "'" + ClosestKnownHint(name, names));
}

std::string FormatResiduals(const std::vector<TrimResidual>& residuals) {
  std::string out;
  for (const TrimResidual& r : residuals) {
    char b[256];
    std::snprintf(b, sizeof b, "  %-28s %13.6g %-10s (scaled %11.4g 1/s)%s\n", r.name.c_str(),
                  r.value, r.unit.c_str(), r.scaled, r.trimmed ? "  trimmed" : "");
    out += b;
  }
  return out;
}

namespace {

// Step 1: the problem's names as indices. InputError at problem.where for
// an unknown name (closest names listed) or one listed twice.
struct TrimIndices {
  std::vector<int> free_states;   ///< tangent coordinates moved
  std::vector<int> residuals;     ///< tangent coordinates whose rate is driven to zero
  std::vector<int> free_signals;  ///< signals offset
  std::vector<int> openings;      ///< signals frozen during the trim
};

std::vector<int> ResolveTangents(const System& system, const std::vector<std::string>& names,
                                 const InputLocation& where) {
  std::vector<int> out;
  for (const std::string& n : names) {
    const int i = ResolveTangent(system, n, where);
    for (int j : out)
      if (j == i) throw InputError(where, "state '" + n + "' listed twice");
    out.push_back(i);
  }
  return out;
}

TrimIndices ResolveTrimProblem(const System& system, const TrimProblem& problem) {
  TrimIndices idx;
  idx.free_states = ResolveTangents(system, problem.free_states, KeyAt(problem.where, "free_states"));
  idx.residuals = ResolveTangents(system, problem.residuals, KeyAt(problem.where, "residuals"));
  idx.free_signals = ResolveSignals(system.signals(), problem.free_signals, problem.where, "free_signals", false);
  idx.openings = ResolveSignals(system.signals(), problem.openings, problem.where, "openings", true);
  return idx;
}

// Steps 2-5 share one iterate: Levenberg-Marquardt on the scaled free
// variables z (the header's method), z_c = dz_c / zscale_c.
class TrimSolver {
 public:
  // Step 2: the model at the starting point; the openings are frozen there.
  TrimSolver(const System& system, double t, const Eigen::VectorXd& x_init, TrimIndices idx,
             const TrimOptions& options, const SignalInjection& injection)
      : system_(system), options_(options), idx_(std::move(idx)), x_init_(x_init) {
    pt_.t = t;
    pt_.x = x_init;
    pt_.injection = injection.empty() ? SignalInjection::None(system.signals()) : injection;
    TangentSpaceModel first = ModelAt(pt_);
    pt_.injection = first.injection();
    result_.evaluations += first.evaluations();
    scale_ = first.tangent_scale();
    zscale_.resize(nz());
    for (int c = 0; c < nfs(); ++c) zscale_[c] = scale_[idx_.free_states[c]];
    for (int c = 0; c < nsig(); ++c) zscale_[nfs() + c] = first.input_scale()[c];
    f_ = first.f0();
    r_ = ScaledResidual(first);
    u_start_ = first.u0();
    lambda_ = options.initial_lambda;
    accept_ = Eigen::VectorXd::Constant(nr(), options.tolerance);
    converged_ = BelowTolerance(r_);
    cur_.emplace(std::move(first));
  }

  // Step 3: accepted steps while some residual is above the tolerance and a
  // step lowers them, up to max_iterations.
  void Iterate() {
    while (!converged_ && nz() > 0 && result_.iterations < options_.max_iterations) {
      if (!Step()) {
        stuck_ = true;
        break;
      }
      ++result_.iterations;
      converged_ = BelowTolerance(r_);
    }
  }

  // Step 4: a trim that stops above the tolerance has converged if it
  // stands at its round-off floor (RoundoffAcceptance).
  void AcceptAtRoundoffFloor() {
    if (converged_ || nz() == 0) return;
    const Eigen::MatrixXd Js = ScaledJacobian();
    accept_ = RoundoffAcceptance(Js, FreeMagnitudes(*cur_, pt_, idx_.free_states, zscale_, nsig()),
                                 MeasuredNoise(Js), options_);
    converged_ = (r_.cwiseAbs().array() < accept_.array()).all();
  }

  // Step 5: every residual, the free variables, the status and the point
  // (the trimmed one or the last iterate).
  TrimResult Report() {
    const auto& specs = system_.tangent_specs();
    for (int i = 0; i < system_.num_tangent(); ++i) {
      TrimResidual tr;
      tr.name = specs[i].name;
      tr.unit = specs[i].unit + "/s";
      tr.value = f_[i];
      tr.scaled = f_[i] / scale_[i];
      for (int j : idx_.residuals) tr.trimmed = tr.trimmed || j == i;
      result_.residuals.push_back(tr);
    }
    ReportVariables();
    double trimmed2 = 0, untrimmed2 = 0;
    for (const TrimResidual& tr : result_.residuals) (tr.trimmed ? trimmed2 : untrimmed2) += tr.scaled * tr.scaled;
    result_.trimmed_residual_norm = std::sqrt(trimmed2);
    result_.untrimmed_residual_norm = std::sqrt(untrimmed2);
    result_.status = converged_ ? TrimStatus::kConverged
                     : (stuck_ || nz() == 0) ? TrimStatus::kNoDescent
                                             : TrimStatus::kIterationLimit;
    if (!converged_) result_.diagnosis = Diagnosis();
    pt_.trim_residual_norm = result_.trimmed_residual_norm;
    result_.point = pt_;
    return std::move(result_);
  }

 private:
  int nfs() const { return static_cast<int>(idx_.free_states.size()); }
  int nsig() const { return static_cast<int>(idx_.free_signals.size()); }
  int nz() const { return nfs() + nsig(); }
  int nr() const { return static_cast<int>(idx_.residuals.size()); }

  TangentSpaceModel ModelAt(const OperatingPoint& p) const {
    return TangentSpaceModel(system_, p, idx_.free_signals, {}, idx_.openings, options_.jacobian);
  }
  Eigen::VectorXd ScaledResidual(const TangentSpaceModel& m) const {
    Eigen::VectorXd r(nr());
    for (int i = 0; i < nr(); ++i) r[i] = m.f0()[idx_.residuals[i]] / scale_[idx_.residuals[i]];
    return r;
  }
  bool BelowTolerance(const Eigen::VectorXd& res) const {
    return (res.cwiseAbs().array() < options_.tolerance).all();
  }

  // The scaled Jacobian dr/dz at the current iterate.
  Eigen::MatrixXd ScaledJacobian() {
    const TangentJacobians J = CentralDifferenceJacobians(*cur_, idx_.free_states, AllColumns(nsig()));
    result_.evaluations += J.evaluations;
    Eigen::MatrixXd Js(nr(), nz());
    for (int i = 0; i < nr(); ++i) {
      const double si = scale_[idx_.residuals[i]];
      for (int c = 0; c < nfs(); ++c) Js(i, c) = J.A(idx_.residuals[i], c) * zscale_[c] / si;
      for (int c = 0; c < nsig(); ++c) Js(i, nfs() + c) = J.B(idx_.residuals[i], c) * zscale_[nfs() + c] / si;
    }
    return Js;
  }

  // The residuals' evaluation noise at the current iterate, measured: r at
  // the iterate moved by a few ulps of every free variable, less the
  // Jacobian's prediction.
  Eigen::VectorXd MeasuredNoise(const Eigen::MatrixXd& Js) {
    Eigen::VectorXd noise = Eigen::VectorXd::Zero(nr());
    const std::vector<int>& vs = cur_->vector_state_of_tangent();
    for (int k = 0; k < kNoiseProbes; ++k) {
      OperatingPoint probe = pt_;
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(system_.num_tangent()), dz(nz());
      for (int c = 0; c < nz(); ++c) {
        const double sign = ((c + k) % 2 == 0) == (k == 2) ? 1.0 : -1.0;
        const int v = c < nfs() ? vs[static_cast<std::size_t>(idx_.free_states[static_cast<std::size_t>(c)])] : -1;
        const double base = c < nfs() ? (v >= 0 ? std::abs(pt_.x[v]) : 0.0) : std::abs(cur_->u0()[c - nfs()]);
        const double step = kNoiseUlps * std::numeric_limits<double>::epsilon() * std::max(base, zscale_[c]) * sign;
        dz[c] = step / zscale_[c];
        if (c < nfs()) dx[idx_.free_states[static_cast<std::size_t>(c)]] = step;
        else probe.injection.delta[idx_.free_signals[static_cast<std::size_t>(c - nfs())]] += step;
      }
      probe.x = system_.Retract(pt_.x, dx);
      TangentSpaceModel m = ModelAt(probe);
      result_.evaluations += m.evaluations();
      noise = noise.cwiseMax((ScaledResidual(m) - r_ - Js * dz).cwiseAbs());
    }
    return noise;
  }

  // One accepted Levenberg-Marquardt step from the current iterate, lambda
  // growing by 10 per rejected trial; false when lambda passes max_lambda.
  bool Step() {
    Eigen::MatrixXd Js = ScaledJacobian();
    // Rows and columns equilibrated to unit norm before the QR: the rank
    // decisions and the backward error are then not set by the units of
    // the variables (a controllable-canonical controller row can weigh
    // 1e8 times an attitude row, and would otherwise leave a residual
    // floor of eps * 1e8 on the light rows). For a consistent square
    // system this is still Newton's step.
    Eigen::VectorXd drow = Js.rowwise().norm();
    for (int i = 0; i < nr(); ++i)
      if (!(drow[i] > 0.0)) drow[i] = 1.0;
    Js = drow.cwiseInverse().asDiagonal() * Js;
    const Eigen::VectorXd rn = r_.cwiseQuotient(drow);
    Eigen::VectorXd dcol = Js.colwise().norm().transpose();
    for (int c = 0; c < nz(); ++c)
      if (!(dcol[c] > 0.0)) dcol[c] = 1.0;
    while (true) {
      // Marquardt damping lambda on the equilibrated step w = dcol .* dz.
      Eigen::MatrixXd aug(nr() + nz(), nz());
      aug.topRows(nr()) = Js * dcol.cwiseInverse().asDiagonal();
      aug.bottomRows(nz()) = std::sqrt(lambda_) * Eigen::MatrixXd::Identity(nz(), nz());
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nr() + nz());
      rhs.head(nr()) = -rn;
      const Eigen::VectorXd dz = aug.colPivHouseholderQr().solve(rhs).cwiseQuotient(dcol);
      OperatingPoint trial = pt_;
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(system_.num_tangent());
      for (int c = 0; c < nfs(); ++c) dx[idx_.free_states[c]] = dz[c] * zscale_[c];
      trial.x = system_.Retract(pt_.x, dx);
      for (int c = 0; c < nsig(); ++c) trial.injection.delta[idx_.free_signals[c]] += dz[nfs() + c] * zscale_[nfs() + c];
      TangentSpaceModel m = ModelAt(trial);
      result_.evaluations += m.evaluations();
      const Eigen::VectorXd r_try = ScaledResidual(m);
      if (r_try.allFinite() && r_try.cwiseQuotient(drow).norm() < rn.norm()) {
        pt_ = trial;
        r_ = r_try;
        f_ = m.f0();
        cur_.emplace(std::move(m));
        lambda_ = std::max(lambda_ / 10.0, 1e-15);
        return true;
      }
      lambda_ *= 10.0;
      if (lambda_ > options_.max_lambda) return false;
    }
  }

  // The free variables' starting and final values (vector coordinates: the
  // value; manifold coordinates: the offset from the start; signals: the
  // used value).
  void ReportVariables() {
    const auto& specs = system_.tangent_specs();
    const SignalRegistry& reg = system_.signals();
    const Eigen::VectorXd local = system_.Local(x_init_, pt_.x);
    const std::vector<int>& vs = cur_->vector_state_of_tangent();
    for (int c = 0; c < nfs(); ++c) {
      const int i = idx_.free_states[c];
      TrimVariable v;
      v.name = specs[i].name;
      v.unit = specs[i].unit;
      if (vs[i] >= 0) {
        v.initial = x_init_[vs[i]];
        v.final = pt_.x[vs[i]];
      } else {
        v.final = local[i];
      }
      result_.variables.push_back(v);
    }
    for (int c = 0; c < nsig(); ++c) {
      TrimVariable v;
      v.name = reg.spec(idx_.free_signals[c]).name;
      v.unit = reg.spec(idx_.free_signals[c]).unit;
      v.is_signal = true;
      v.initial = u_start_[c];
      v.final = cur_->u0()[c];
      result_.variables.push_back(v);
    }
  }

  // What stopped a trim that did not converge, and the chosen residuals
  // above their acceptance with values and units.
  std::string Diagnosis() const {
    std::string msg = "trim did not converge (" + std::to_string(result_.iterations) + " iterations" +
                      (stuck_ ? ", no step lowers the residuals" : "") + "); residuals above " +
                      Num(options_.tolerance) + " 1/s (scaled) and above their round-off floor:";
    Eigen::VectorXd accept_of_tangent = Eigen::VectorXd::Constant(system_.num_tangent(), options_.tolerance);
    for (int i = 0; i < nr(); ++i) accept_of_tangent[idx_.residuals[i]] = accept_[i];
    for (int i = 0; i < system_.num_tangent(); ++i) {
      const TrimResidual& tr = result_.residuals[static_cast<std::size_t>(i)];
      if (tr.trimmed && std::abs(tr.scaled) >= accept_of_tangent[i])
        msg += " " + tr.name + " = " + Num(tr.value) + " " + tr.unit + " (scaled " + Num(tr.scaled) + ")";
    }
    return msg;
  }

  const System& system_;
  const TrimOptions& options_;
  const TrimIndices idx_;
  const Eigen::VectorXd x_init_;
  OperatingPoint pt_;                     // the current iterate
  std::optional<TangentSpaceModel> cur_;  // the model at pt_
  Eigen::VectorXd scale_;                 // tangent scales at the start
  Eigen::VectorXd zscale_;                // scale of each free variable
  Eigen::VectorXd f_, r_;                 // tangent rate and scaled residuals at pt_
  Eigen::VectorXd u_start_;               // the free signals' used values at the start
  Eigen::VectorXd accept_;                // acceptance of each residual [1/s]
  double lambda_ = 0;
  bool converged_ = false, stuck_ = false;
  TrimResult result_;
};

}  // namespace

std::string TrimOptions::Validate() const {
  return OptionCheck()
      .Positive("tolerance", tolerance)
      .AtLeast("roundoff_factor", roundoff_factor, 0)
      .AtLeast("max_iterations", max_iterations, 0)
      .Positive("initial_lambda", initial_lambda)
      .Exceeds("max_lambda", max_lambda, initial_lambda)
      .Nested("jacobian", jacobian.Validate())
      .message();
}

TrimResult Trim(const System& system, double t, const Eigen::VectorXd& x_init,
                const TrimProblem& problem, const TrimOptions& options,
                const SignalInjection& injection) {
  if (const std::string problem_text = options.Validate(); !problem_text.empty())
    throw std::invalid_argument("Trim: " + problem_text);
  TrimSolver solver(system, t, x_init, ResolveTrimProblem(system, problem), options, injection);
  solver.Iterate();
  solver.AcceptAtRoundoffFloor();
  return solver.Report();
}

}  // namespace lvlin
