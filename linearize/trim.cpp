#include "linearize/trim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "lib/closest_names.h"
#include "lib/format_number.h"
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

TrimResult Trim(const System& system, double t, const Eigen::VectorXd& x_init,
                const TrimProblem& problem, const TrimOptions& options,
                const SignalInjection& injection) {
  const SignalRegistry& reg = system.signals();
  const auto& specs = system.tangent_specs();
  const int nt = system.num_tangent();

  std::vector<int> free_states, residual_idx;
  for (const std::string& n : problem.free_states) {
    const int i = ResolveTangent(system, n, KeyAt(problem.where, "free_states"));
    for (int j : free_states)
      if (j == i) throw InputError(KeyAt(problem.where, "free_states"), "state '" + n + "' listed twice");
    free_states.push_back(i);
  }
  for (const std::string& n : problem.residuals) {
    const int i = ResolveTangent(system, n, KeyAt(problem.where, "residuals"));
    for (int j : residual_idx)
      if (j == i) throw InputError(KeyAt(problem.where, "residuals"), "state '" + n + "' listed twice");
    residual_idx.push_back(i);
  }
  const std::vector<int> free_signals =
      ResolveSignals(reg, problem.free_signals, problem.where, "free_signals", false);
  const std::vector<int> openings =
      ResolveSignals(reg, problem.openings, problem.where, "openings", true);

  OperatingPoint pt;
  pt.t = t;
  pt.x = x_init;
  pt.injection = injection.empty() ? SignalInjection::None(reg) : injection;

  TrimResult result;
  const int nsig = static_cast<int>(free_signals.size());
  const int nfs = static_cast<int>(free_states.size());
  const int nz = nfs + nsig, nr = static_cast<int>(residual_idx.size());

  auto model_at = [&](const OperatingPoint& p) {
    return TangentSpaceModel(system, p, free_signals, {}, openings, options.jacobian);
  };
  TangentSpaceModel first = model_at(pt);
  pt.injection = first.injection();  // openings frozen at the starting point
  result.evaluations += first.evaluations();
  const Eigen::VectorXd scale = first.tangent_scale();
  const Eigen::VectorXd sig_scale = first.input_scale();
  Eigen::VectorXd zscale(nz);
  for (int c = 0; c < nfs; ++c) zscale[c] = scale[free_states[c]];
  for (int c = 0; c < nsig; ++c) zscale[nfs + c] = sig_scale[c];

  auto scaled_residual = [&](const TangentSpaceModel& m) {
    Eigen::VectorXd r(nr);
    for (int i = 0; i < nr; ++i) r[i] = m.f0()[residual_idx[i]] / scale[residual_idx[i]];
    return r;
  };

  Eigen::VectorXd f = first.f0();
  Eigen::VectorXd r = scaled_residual(first);
  Eigen::VectorXd u_start = first.u0();
  double lambda = options.initial_lambda;
  // Per-residual acceptance: the tolerance, or the round-off floor of the
  // residual when that is larger (RoundoffFloor, updated with every Jacobian).
  Eigen::VectorXd accept = Eigen::VectorXd::Constant(nr, options.tolerance);
  auto within = [&](const Eigen::VectorXd& res) { return (res.cwiseAbs().array() < accept.array()).all(); };
  auto below_tolerance = [&](const Eigen::VectorXd& res) { return (res.cwiseAbs().array() < options.tolerance).all(); };
  bool converged = below_tolerance(r);
  bool stuck = false;
  {
    // The model at the current iterate; rebuilt after every accepted step.
    std::optional<TangentSpaceModel> cur;
    cur.emplace(std::move(first));
    // The scaled Jacobian dr/dz at the current iterate.
    auto scaled_jacobian = [&] {
      const TangentJacobians J = CentralDifferenceJacobians(*cur, free_states, AllColumns(nsig));
      result.evaluations += J.evaluations;
      Eigen::MatrixXd Js(nr, nz);
      for (int i = 0; i < nr; ++i) {
        const double si = scale[residual_idx[i]];
        for (int c = 0; c < nfs; ++c) Js(i, c) = J.A(residual_idx[i], c) * zscale[c] / si;
        for (int c = 0; c < nsig; ++c) Js(i, nfs + c) = J.B(residual_idx[i], c) * zscale[nfs + c] / si;
      }
      return Js;
    };
    // The residuals' evaluation noise at the current iterate, measured: r at
    // the iterate moved by a few ulps of every free variable, less the
    // Jacobian's prediction.
    auto measured_noise = [&](const Eigen::MatrixXd& Js) {
      Eigen::VectorXd noise = Eigen::VectorXd::Zero(nr);
      const std::vector<int>& vs = cur->vector_state_of_tangent();
      for (int k = 0; k < kNoiseProbes; ++k) {
        OperatingPoint probe = pt;
        Eigen::VectorXd dx = Eigen::VectorXd::Zero(nt), dz(nz);
        for (int c = 0; c < nz; ++c) {
          const double sign = ((c + k) % 2 == 0) == (k == 2) ? 1.0 : -1.0;
          const int v = c < nfs ? vs[static_cast<std::size_t>(free_states[static_cast<std::size_t>(c)])] : -1;
          const double base = c < nfs ? (v >= 0 ? std::abs(pt.x[v]) : 0.0) : std::abs(cur->u0()[c - nfs]);
          const double step = kNoiseUlps * std::numeric_limits<double>::epsilon() * std::max(base, zscale[c]) * sign;
          dz[c] = step / zscale[c];
          if (c < nfs) dx[free_states[static_cast<std::size_t>(c)]] = step;
          else probe.injection.delta[free_signals[static_cast<std::size_t>(c - nfs)]] += step;
        }
        probe.x = system.Retract(pt.x, dx);
        TangentSpaceModel m = model_at(probe);
        result.evaluations += m.evaluations();
        noise = noise.cwiseMax((scaled_residual(m) - r - Js * dz).cwiseAbs());
      }
      return noise;
    };
    while (!converged && nz > 0 && result.iterations < options.max_iterations) {
      Eigen::MatrixXd Js = scaled_jacobian();
      // Rows and columns equilibrated to unit norm before the QR: the rank
      // decisions and the backward error are then not set by the units of
      // the variables (a controllable-canonical controller row can weigh
      // 1e8 times an attitude row, and would otherwise leave a residual
      // floor of eps * 1e8 on the light rows). For a consistent square
      // system this is still Newton's step.
      Eigen::VectorXd drow = Js.rowwise().norm();
      for (int i = 0; i < nr; ++i)
        if (!(drow[i] > 0.0)) drow[i] = 1.0;
      Js = drow.cwiseInverse().asDiagonal() * Js;
      const Eigen::VectorXd rn = r.cwiseQuotient(drow);
      Eigen::VectorXd dcol = Js.colwise().norm().transpose();
      for (int c = 0; c < nz; ++c)
        if (!(dcol[c] > 0.0)) dcol[c] = 1.0;
      bool accepted = false;
      while (!accepted) {
        // Marquardt damping lambda on the equilibrated step w = dcol .* dz.
        Eigen::MatrixXd aug(nr + nz, nz);
        aug.topRows(nr) = Js * dcol.cwiseInverse().asDiagonal();
        aug.bottomRows(nz) = std::sqrt(lambda) * Eigen::MatrixXd::Identity(nz, nz);
        Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nr + nz);
        rhs.head(nr) = -rn;
        const Eigen::VectorXd dz = aug.colPivHouseholderQr().solve(rhs).cwiseQuotient(dcol);
        OperatingPoint trial = pt;
        Eigen::VectorXd dx = Eigen::VectorXd::Zero(nt);
        for (int c = 0; c < nfs; ++c) dx[free_states[c]] = dz[c] * zscale[c];
        trial.x = system.Retract(pt.x, dx);
        for (int c = 0; c < nsig; ++c) trial.injection.delta[free_signals[c]] += dz[nfs + c] * zscale[nfs + c];
        TangentSpaceModel m = model_at(trial);
        result.evaluations += m.evaluations();
        const Eigen::VectorXd r_try = scaled_residual(m);
        if (r_try.allFinite() && r_try.cwiseQuotient(drow).norm() < rn.norm()) {
          pt = trial;
          r = r_try;
          f = m.f0();
          cur.emplace(std::move(m));
          lambda = std::max(lambda / 10.0, 1e-15);
          accepted = true;
        } else {
          lambda *= 10.0;
          if (lambda > options.max_lambda) break;
        }
      }
      if (!accepted) {
        stuck = true;
        break;
      }
      ++result.iterations;
      converged = below_tolerance(r);
    }
    // Iterations run while they lower the residuals; a trim that stops above
    // the tolerance has converged if it stands at its round-off floor.
    if (!converged && nz > 0) {
      const Eigen::MatrixXd Js = scaled_jacobian();
      accept = RoundoffAcceptance(Js, FreeMagnitudes(*cur, pt, free_states, zscale, nsig), measured_noise(Js), options);
      converged = within(r);
    }
    // Report.
    for (int i = 0; i < nt; ++i) {
      TrimResidual tr;
      tr.name = specs[i].name;
      tr.unit = specs[i].unit + "/s";
      tr.value = f[i];
      tr.scaled = f[i] / scale[i];
      for (int j : residual_idx) tr.trimmed = tr.trimmed || j == i;
      result.residuals.push_back(tr);
    }
    const Eigen::VectorXd local = system.Local(x_init, pt.x);
    const std::vector<int>& vs = cur->vector_state_of_tangent();
    for (int c = 0; c < nfs; ++c) {
      const int i = free_states[c];
      TrimVariable v;
      v.name = specs[i].name;
      v.unit = specs[i].unit;
      if (vs[i] >= 0) {
        v.initial = x_init[vs[i]];
        v.final = pt.x[vs[i]];
      } else {
        v.final = local[i];
      }
      result.variables.push_back(v);
    }
    for (int c = 0; c < nsig; ++c) {
      TrimVariable v;
      v.name = reg.spec(free_signals[c]).name;
      v.unit = reg.spec(free_signals[c]).unit;
      v.is_signal = true;
      v.initial = u_start[c];
      v.final = cur->u0()[c];
      result.variables.push_back(v);
    }
  }
  double trimmed2 = 0, untrimmed2 = 0;
  for (const TrimResidual& tr : result.residuals) (tr.trimmed ? trimmed2 : untrimmed2) += tr.scaled * tr.scaled;
  result.trimmed_residual_norm = std::sqrt(trimmed2);
  result.untrimmed_residual_norm = std::sqrt(untrimmed2);

  if (!converged) {
    std::string msg = "trim did not converge (" + std::to_string(result.iterations) + " iterations" +
                      (stuck ? ", no step lowers the residuals" : "") +
                      "); residuals above " + Num(options.tolerance) + " 1/s (scaled) and above their round-off floor:";
    Eigen::VectorXd accept_of_tangent = Eigen::VectorXd::Constant(nt, options.tolerance);
    for (int i = 0; i < nr; ++i) accept_of_tangent[residual_idx[i]] = accept[i];
    for (int i = 0; i < nt; ++i) {
      const TrimResidual& tr = result.residuals[static_cast<std::size_t>(i)];
      if (tr.trimmed && std::abs(tr.scaled) >= accept_of_tangent[i])
        msg += " " + tr.name + " = " + Num(tr.value) + " " + tr.unit + " (scaled " + Num(tr.scaled) + ")";
    }
    throw InputError(problem.where, msg);
  }
  pt.trim_residual_norm = result.trimmed_residual_norm;
  result.point = pt;
  return result;
}

}  // namespace lvlin
