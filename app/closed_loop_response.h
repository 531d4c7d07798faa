#pragma once
// Closed-loop time responses of the vehicle at its operating point, GNC and
// TVC loops closed: the linearised model's step and impulse responses from
// the attitude commands and the wind inputs, and the nonlinear model's
// response to a small step of the same input from the same trimmed state,
// which the linear step must match (the check that the linear model is the
// vehicle's).
//
//   nonlinear(t) = (y(t; u0 + a step) - y(t; u0)) / a
//
// both runs of the nonlinear plant (models/simulation.h, RK4) starting at
// the trimmed state with the trim's signal offsets, so the difference
// removes the frozen-time model's affine drift (the free vertical
// acceleration) to first order; a is small (ClosedLoopResponseOptions) and
// what is left is the linearisation error plus the effect of the flight
// time advancing (mass, thrust, programme), which the frozen-time model
// leaves out. Reported per output: the largest |linear - nonlinear| over the
// window relative to the largest nonlinear response of that input in the
// output's unit.
//
// Units: responses per unit of the input (output unit / input unit), time in
// seconds from the operating point's flight time.

#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "analysis/time_response.h"
#include "app/analysis_request.h"
#include "linearize/linearize.h"
#include "linearize/operating_point.h"

namespace lvlin {

class LaunchVehiclePlant;

struct ClosedLoopResponseOptions {
  TimeGrid grid{3.0, 0.01};  ///< window and sample interval (s)
  double simulation_step_s = 1e-3;  ///< RK4 step of the nonlinear runs (s)
  double attitude_step_rad = 1e-4;  ///< small step of an attitude command (rad)
  double wind_step_m_s = 0.01;      ///< small step of a wind input (m/s)

  /// std::invalid_argument naming the field.
  void Validate() const;
};

/// One input's responses.
struct ClosedLoopInputResponse {
  std::string input, input_unit;
  double amplitude = 0;  ///< the nonlinear step's size (input unit)
  TimeResponse step, impulse;  ///< linear, per unit input
  Eigen::MatrixXd nonlinear;   ///< samples x outputs, per unit input (the small step)
  /// Per output: max |linear - nonlinear| over the window relative to the
  /// largest nonlinear response of this input among the outputs of the same
  /// unit (so a weakly cross-coupled output is judged on the scale of the
  /// response it couples from; 0 when all of them are identically 0).
  std::vector<double> relative_difference;
};

struct ClosedLoopResponses {
  LinearizationRequest request;  ///< inputs, outputs, no openings
  TaylorApproximation taylor;    ///< the closed-loop model
  std::vector<ClosedLoopInputResponse> inputs;
  long evaluations = 0;  ///< linearisation and simulations
};

/// Dynamic pressure (Pa) below which the wind inputs and the aerodynamic
/// angles are left out of the default request: near zero airspeed (lift-off)
/// alpha = atan2(w, u) is not a small-signal quantity (any gust turns it by
/// radians) and the wind has no aerodynamic authority.
inline constexpr double kClosedLoopMinDynamicPressure = 1000.0;

/// lvlin's default request at `point`: inputs gnc.pitch_ref, gnc.yaw_ref
/// (roll too when the plant has roll authority) and, from
/// kClosedLoopMinDynamicPressure on, wind.disturbance.y and .z; outputs
/// body.pitch, body.yaw, the first nozzle's angles and (same condition)
/// aero.alpha, aero.beta; no openings. Empty when the GNC is disabled (no
/// loop to close).
LinearizationRequest DefaultClosedLoopRequest(const LaunchVehiclePlant& plant, const OperatingPoint& point);

/// The request of the case: the default above with the case's
/// [analysis.closed_loop] `inputs` and `outputs` (`analysis`), each
/// where given, in its place (so a case with the GNC disabled gets the TVC
/// loops' responses it asks for). No inputs when either list ends up empty.
/// The nonlinear small step of an input is wind_step_m_s for a wind input
/// and attitude_step_rad (in the input's own unit) for any other.
LinearizationRequest ClosedLoopRequest(const LaunchVehiclePlant& plant, const AnalysisRequest& analysis,
                                       const OperatingPoint& point);

/// The responses above for `request` at `point`.
ClosedLoopResponses ComputeClosedLoopResponses(const LaunchVehiclePlant& plant, const OperatingPoint& point,
                                               const LinearizationRequest& request,
                                               const ClosedLoopResponseOptions& options = {},
                                               const LinearizeOptions& linearize = {});

/// Report section "closed_loop": {"window_s", "interval_s", "inputs": [{"input",
/// "unit", "amplitude", "outputs": [{"output", "unit", "step_final",
/// "step_peak", "nonlinear_peak", "relative_difference"}]}]}.
nlohmann::json ClosedLoopJson(const ClosedLoopResponses& r);
/// The same as a Markdown table with a sentence on the method.
std::string ClosedLoopMarkdown(const ClosedLoopResponses& r);

}  // namespace lvlin
