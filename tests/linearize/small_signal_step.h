#pragma once
// Linear against nonlinear: the small-signal step response of the launcher
// plant, the check every linearisation test of a vehicle ends with.
//
// A step of `step` (in the input signal's unit) is added to input signal
// `input` at operating point `point` with `opening` cut (frozen time t =
// point.t). The nonlinear plant is integrated twice by RK4 (with and without
// the step; the quaternion renormalised after every step), the linear model
//     dx' = A dx + B(:, input) step,   dy = C dx + D(:, input) step
// once with the same step size, and for every output
//     peak  = max_t |y_step(t) - y_nominal(t)|     (the nonlinear deviation)
//     worst = max_t |dy(t) - (y_step(t) - y_nominal(t))|
// over steps * dt seconds. The nominal run removes the frozen-time drift of a
// launcher point (its translational acceleration is not trimmed), so worst /
// peak measures the linearisation error alone, of order step / (the signal's
// nonlinear scale).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "lib/linear_model.h"
#include "linearize/numerical_jacobian.h"
#include "linearize/operating_point.h"
#include "models/launch_vehicle_plant.h"

namespace lvlin::testing {

struct StepComparison {
  std::vector<std::string> outputs;
  Eigen::ArrayXd peak;   ///< max |nonlinear deviation| per output (output's unit)
  Eigen::ArrayXd worst;  ///< max |linear - nonlinear deviation| per output
};

/// The comparison above. `model` must have `input` among its inputs and every
/// name of `outputs` among its outputs (ADD_FAILURE otherwise).
inline StepComparison CompareSmallStep(const LaunchVehiclePlant& plant, const OperatingPoint& point,
                                       const LinearModel& model, const std::string& input,
                                       const std::vector<std::string>& outputs, const std::string& opening,
                                       double step, double dt, int steps) {
  auto index_of = [](const std::vector<std::string>& names, const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) ADD_FAILURE() << "the linear model has no signal " << name;
    return it == names.end() ? 0 : static_cast<int>(it - names.begin());
  };
  const int col = index_of(model.input_names, input);
  std::vector<int> rows;
  for (const auto& o : outputs) rows.push_back(index_of(model.output_names, o));

  const SignalRegistry& reg = plant.signals();
  const int cmd = *reg.Find(input);
  std::vector<int> out_ids;
  for (const auto& o : outputs) out_ids.push_back(*reg.Find(o));
  const TangentSpaceModel tsm(plant, point, {cmd}, out_ids, reg.Resolve(opening));

  auto simulate = [&](double du, std::vector<Eigen::VectorXd>* ys) {
    SignalInjection inj = tsm.injection();
    inj.delta[cmd] += du;
    SignalValues v;
    Eigen::VectorXd x = point.x, k1, k2, k3, k4;
    auto f = [&](const Eigen::VectorXd& xx, Eigen::VectorXd* d) { plant.Evaluate(point.t, xx, &inj, &v, d); };
    for (int n = 0; n <= steps; ++n) {
      f(x, &k1);
      Eigen::VectorXd y(out_ids.size());
      for (size_t k = 0; k < out_ids.size(); ++k) y[k] = v.computed(out_ids[k]);
      ys->push_back(y);
      if (n == steps) break;
      f(x + 0.5 * dt * k1, &k2);
      f(x + 0.5 * dt * k2, &k3);
      f(x + dt * k3, &k4);
      x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      x.segment<4>(plant.attitude().x).normalize();
    }
  };
  std::vector<Eigen::VectorXd> nominal, stepped;
  simulate(0.0, &nominal);
  simulate(step, &stepped);

  const int p = static_cast<int>(outputs.size());
  Eigen::MatrixXd c(p, model.num_states());
  Eigen::VectorXd d(p);
  for (int k = 0; k < p; ++k) {
    c.row(k) = model.C.row(rows[k]);
    d(k) = model.D(rows[k], col);
  }
  const Eigen::VectorXd bu = model.B.col(col) * step;
  auto g = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd { return model.A * z + bu; };
  StepComparison r{outputs, Eigen::ArrayXd::Zero(p), Eigen::ArrayXd::Zero(p)};
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(model.num_states());
  for (int n = 0; n <= steps; ++n) {
    const Eigen::VectorXd y_lin = c * dx + d * step;
    const Eigen::VectorXd y_nl = stepped[n] - nominal[n];
    r.peak = r.peak.max(y_nl.array().abs());
    r.worst = r.worst.max((y_lin - y_nl).array().abs());
    if (n == steps) break;
    const Eigen::VectorXd k1 = g(dx), k2 = g(dx + 0.5 * dt * k1), k3 = g(dx + 0.5 * dt * k2),
                          k4 = g(dx + dt * k3);
    dx += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return r;
}

/// Expects every output to move (peak > 0) and the linear response to stay
/// within `fraction` of the nonlinear peak; records worst / peak per output.
inline void ExpectLinearMatchesNonlinear(const StepComparison& r, double fraction) {
  for (size_t k = 0; k < r.outputs.size(); ++k) {
    EXPECT_GT(r.peak[k], 0.0) << r.outputs[k];
    EXPECT_LT(r.worst[k], fraction * r.peak[k])
        << r.outputs[k] << ": worst " << r.worst[k] << " peak " << r.peak[k];
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.3g", r.worst[k] / r.peak[k]);
    ::testing::Test::RecordProperty("relative_error_" + r.outputs[k], ratio);
  }
}

}  // namespace lvlin::testing
