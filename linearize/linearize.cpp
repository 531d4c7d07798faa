#include "linearize/linearize.h"

#include <cstdio>
#include <limits>
#include <stdexcept>

#include "lib/option_check.h"

namespace lvlin {
namespace {

std::string JoinList(const std::vector<std::string>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s + "]";
}

}  // namespace

std::string LinearizationRequest::ToString() const {
  return "inputs=" + JoinList(inputs) + "; outputs=" + JoinList(outputs) +
         "; openings=" + JoinList(openings);
}

std::vector<int> ResolveSignals(const SignalRegistry& registry,
                                const std::vector<std::string>& names, const InputLocation& where,
                                const std::string& list, bool allow_repeats) {
  InputLocation at = where;
  at.key = where.key.empty() ? list : where.key + "." + list;
  std::vector<int> ids;
  for (const std::string& name : names) {
    std::vector<int> r;
    try {
      // Inputs and openings receive an injection: a readout would give a
      // zero column or cut nothing.
      if (list == "inputs" || list == "free_signals")
        r = registry.ResolveInjectable(name, "an input point");
      else if (list == "openings")
        r = registry.ResolveInjectable(name, "a loop opening");
      else
        r = registry.Resolve(name);
    } catch (const InputError& e) {
      throw InputError(at, e.problem());
    }
    for (int id : r) {
      if (!allow_repeats)
        for (int seen : ids)
          if (seen == id)
            throw InputError(at, "signal '" + registry.spec(id).name + "' listed twice");
      ids.push_back(id);
    }
  }
  return ids;
}

std::string LinearizeOptions::Validate() const {
  return OptionCheck()
      .AtLeast("threads", threads, 0)
      .Nested("jacobian", jacobian.Validate())
      .Nested("pattern_probe", pattern_probe.Validate())
      .message();
}

TaylorApproximation FirstOrderTaylorApproximation(const System& system, const OperatingPoint& point,
                                                  const LinearizationRequest& request,
                                                  const LinearizeOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("FirstOrderTaylorApproximation: " + problem);
  const SignalRegistry& reg = system.signals();
  const std::vector<int> in = ResolveSignals(reg, request.inputs, request.where, "inputs", false);
  const std::vector<int> out = ResolveSignals(reg, request.outputs, request.where, "outputs", true);
  const std::vector<int> open =
      ResolveSignals(reg, request.openings, request.where, "openings", true);

  const TangentSpaceModel tsm(system, point, in, out, open, options.jacobian);
  TaylorApproximation r;
  TangentJacobians J;
  std::string method = "central differences";
  if (options.jacobian_method == JacobianMethod::kColoured) {
    r.jacobian_pattern = options.jacobian_pattern;
    if (!r.jacobian_pattern) {
      r.jacobian_pattern = std::make_shared<const JacobianPattern>(
          ProbeJacobianPattern(tsm, options.pattern_probe, nullptr, options.threads));
    }
    SparseJacobianResult sj = ColouredCentralDifferenceJacobians(tsm, *r.jacobian_pattern, options.threads);
    J = std::move(sj.jacobians);
    r.jacobian_colours = sj.num_colours;
    method = sj.note;
  } else {
    J = CentralDifferenceJacobians(tsm, options.threads);
  }

  LinearModel& lm = r.model;
  lm.A = J.A;
  lm.B = J.B;
  lm.C = J.C;
  lm.D = J.D;
  for (const SignalSpec& s : system.tangent_specs()) {
    lm.state_names.push_back(s.name);
    lm.state_units.push_back(s.unit);
  }
  for (int id : in) {
    lm.input_names.push_back(reg.spec(id).name);
    lm.input_units.push_back(reg.spec(id).unit);
  }
  for (int id : out) {
    lm.output_names.push_back(reg.spec(id).name);
    lm.output_units.push_back(reg.spec(id).unit);
  }
  r.f0 = tsm.f0();
  r.f0_scaled = tsm.f0().cwiseQuotient(tsm.tangent_scale());
  r.u0 = tsm.u0();
  r.y0 = tsm.y0();
  r.evaluations = tsm.evaluations();

  Provenance& pv = lm.provenance;
  pv.source = options.source;
  pv.flight_time_s = point.t;
  pv.trim_residual_norm = point.trim_residual_norm;
  char buf[160];
  std::snprintf(buf, sizeof buf,
                ", relative step %.3g, %ld model evaluations; "
                "untrimmed |f0/scale| = %.6g 1/s",
                options.jacobian.relative_step, r.evaluations, r.f0_scaled.norm());
  pv.notes = request.ToString() + "; method: " + method + buf;

  ModelOperatingPoint op;
  op.t_s = point.t;
  op.x0 = point.x;
  for (const SignalSpec& s : system.state_specs()) {
    op.x0_names.push_back(s.name);
    op.x0_units.push_back(s.unit);
  }
  op.u0 = r.u0;
  op.y0 = r.y0;
  op.residual = r.f0;
  lm.operating_point = std::move(op);
  return r;
}

LinearModel Linearize(const System& system, const OperatingPoint& point,
                      const LinearizationRequest& request, const LinearizeOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("Linearize: " + problem);
  return FirstOrderTaylorApproximation(system, point, request, options).model;
}

LinearModel Linearize(const System& system, double t, const Eigen::VectorXd& x0,
                      const LinearizationRequest& request, const LinearizeOptions& options) {
  OperatingPoint p;
  p.t = t;
  p.x = x0;
  return Linearize(system, p, request, options);
}

}  // namespace lvlin
