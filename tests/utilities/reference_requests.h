#pragma once
// Analysis requests built in code, beside the reference vehicles of
// models/reference_vehicles.h (which are the vehicle alone: the request is
// the application's, app/analysis_request.h).
//
//   const VehicleCase c = VegaLikeLiftoffCase();
//   const RunCaseResult r = RunCase(c, testing::VegaLikeLiftoffRequest());

#include "app/analysis_request.h"

namespace lvlin::testing {

/// The request of VegaLikeLiftoffCase(): linearised at lift-off (t = 0, the
/// case's initial state), GNC open at gnc.piston_cmd, the piston commands
/// and the wind disturbance in, the nozzle, piston, hinge, attitude,
/// aerodynamic and GNC signals out; Bode pairs from piston1.cmd to
/// nozzle.yaw and piston2.force; the GNC pitch and yaw loops broken at the
/// channel commands and the two actuator loops at the motor commands.
inline AnalysisRequest VegaLikeLiftoffRequest() {
  AnalysisRequest r;
  r.flight_time = 0;
  r.inputs = {"piston1.cmd", "piston2.cmd", "wind.disturbance.y", "wind.disturbance.z"};
  r.outputs = {"nozzle.pitch", "nozzle.yaw", "piston1.pos", "piston2.pos", "piston1.force",
               "piston2.force", "nozzle.hinge_force.x", "nozzle.hinge_force.y", "nozzle.hinge_force.z",
               "nozzle.hinge_torque.x", "nozzle.hinge_torque.y", "nozzle.hinge_torque.z", "body.pitch",
               "body.yaw", "body.roll", "body.rate.p", "body.rate.q", "body.rate.r", "imu.att.pitch",
               "imu.att.yaw", "imu.rate.q", "imu.rate.r", "aero.alpha", "aero.beta", "gnc.pitch_cmd",
               "gnc.yaw_cmd", "gnc.piston_cmd"};
  r.openings = {"gnc.piston_cmd"};
  r.bode = {{"piston1.cmd", "nozzle.yaw"}, {"piston1.cmd", "piston2.force"}};
  r.loops = {{"gnc.pitch", "gnc.pitch_cmd", "gnc.pitch_cmd", {"gnc.pitch_cmd"}, -1.0},
             {"gnc.yaw", "gnc.yaw_cmd", "gnc.yaw_cmd", {"gnc.yaw_cmd"}, -1.0},
             {"actuator.piston1", "piston1.motor_cmd", "piston1.motor_cmd", {"piston1.motor_cmd"}, -1.0},
             {"actuator.piston2", "piston2.motor_cmd", "piston2.motor_cmd", {"piston2.motor_cmd"}, -1.0}};
  return r;
}

}  // namespace lvlin::testing
