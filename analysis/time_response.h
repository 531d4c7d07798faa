#pragma once
// Step and impulse responses of a continuous linear model
// dx/dt = A x + B u, y = C x + D u, from x(0) = 0, sampled every dt seconds.
//
//   const TimeResponse s = ComputeTimeResponse(model, TimeResponseKind::kStep, 0, {5.0, 0.01});
//   // s.outputs(k, j): output j at t = s.time[k], per unit of input 0
//
// Exact discretisation: the input is held between samples (a step is
// exactly that), so x_{k+1} = Phi x_k + Gamma u_k with
//   [Phi Gamma; 0 I] = exp([A B; 0 0] dt)
// (Van Loan), one matrix exponential (Pade with scaling and squaring) for
// the whole response. The impulse response y(t) = C exp(A t) B is the
// free response from x(0+) = B (the D term is a Dirac at t = 0 and is
// left out of the samples). No integration error: the samples are those of
// the continuous response to round-off, whatever dt, also for stiff models
// (a rod mode at 80 Hz sampled at 100 Hz). Unstable models give growing
// responses, as they should.
//
// Units: per unit of the input (the output's unit per the input's unit),
// time in seconds.

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "lib/linear_model.h"

namespace lvlin {

enum class TimeResponseKind { kStep, kImpulse };

/// "step" / "impulse".
const char* TimeResponseKindName(TimeResponseKind kind);

struct TimeGrid {
  double t_end_s = 5.0;   ///< last sample time (s), > 0
  double step_s = 0.01;   ///< sample interval (s), > 0, at most t_end_s

  /// std::invalid_argument naming the field when not positive and finite, or
  /// when the grid would have more than 1e6 samples.
  void Validate() const;
  int num_samples() const;  ///< floor(t_end / step + 1e-9) + 1, t = 0 included
};

struct TimeResponse {
  TimeResponseKind kind = TimeResponseKind::kStep;
  std::string input;               ///< input name
  std::vector<std::string> outputs_names, output_units;
  std::vector<double> time;        ///< s, from 0
  Eigen::MatrixXd outputs;         ///< samples x outputs, per unit input
};

/// Response of every output to a unit step or impulse at `input` (0-based).
/// std::out_of_range for a bad index; TimeGrid::Validate's errors.
TimeResponse ComputeTimeResponse(const LinearModel& model, TimeResponseKind kind, int input, const TimeGrid& grid);

}  // namespace lvlin
