#include "analysis/time_response.h"

#include <cmath>
#include <stdexcept>

#include <unsupported/Eigen/MatrixFunctions>

namespace lvlin {

const char* TimeResponseKindName(TimeResponseKind kind) {
  return kind == TimeResponseKind::kStep ? "step" : "impulse";
}

void TimeGrid::Validate() const {
  if (!(std::isfinite(t_end_s) && t_end_s > 0))
    throw std::invalid_argument("TimeGrid::t_end_s must be positive and finite, got " + std::to_string(t_end_s));
  if (!(std::isfinite(step_s) && step_s > 0 && step_s <= t_end_s))
    throw std::invalid_argument("TimeGrid::step_s must be positive and at most t_end_s, got " +
                                std::to_string(step_s));
  if (t_end_s / step_s > 1e6)
    throw std::invalid_argument("TimeGrid: more than 1e6 samples (t_end_s / step_s = " +
                                std::to_string(t_end_s / step_s) + ")");
}

int TimeGrid::num_samples() const { return static_cast<int>(std::floor(t_end_s / step_s + 1e-9)) + 1; }

TimeResponse ComputeTimeResponse(const LinearModel& model, TimeResponseKind kind, int input, const TimeGrid& grid) {
  grid.Validate();
  if (input < 0 || input >= model.num_inputs())
    throw std::out_of_range("ComputeTimeResponse: input " + std::to_string(input) + " of " +
                            std::to_string(model.num_inputs()));
  const int n = model.num_states(), p = model.num_outputs(), samples = grid.num_samples();
  TimeResponse r;
  r.kind = kind;
  r.input = static_cast<std::size_t>(input) < model.input_names.size() ? model.input_names[static_cast<std::size_t>(input)] : "";
  r.outputs_names = model.output_names;
  r.output_units = model.output_units;
  r.time.resize(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) r.time[static_cast<std::size_t>(k)] = k * grid.step_s;
  r.outputs.resize(samples, p);

  // Van Loan: exp([A b; 0 0] dt) = [Phi Gamma; 0 1].
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + 1, n + 1);
  aug.topLeftCorner(n, n) = model.A * grid.step_s;
  aug.topRightCorner(n, 1) = model.B.col(input) * grid.step_s;
  const Eigen::MatrixXd e = aug.exp();
  const Eigen::MatrixXd phi = e.topLeftCorner(n, n);
  const Eigen::VectorXd gamma = e.topRightCorner(n, 1);

  const bool step = kind == TimeResponseKind::kStep;
  Eigen::VectorXd x = step ? Eigen::VectorXd::Zero(n) : Eigen::VectorXd(model.B.col(input));
  const Eigen::VectorXd d = step ? Eigen::VectorXd(model.D.col(input)) : Eigen::VectorXd::Zero(p);
  for (int k = 0; k < samples; ++k) {
    r.outputs.row(k) = (model.C * x + d).transpose();
    x = phi * x;
    if (step) x += gamma;
  }
  return r;
}

}  // namespace lvlin
