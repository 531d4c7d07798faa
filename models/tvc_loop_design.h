#pragma once
// The gains of a piston's TVC small loop (models/vehicle_params.h
// TvcLoopParams) from the closed-loop response wanted: natural frequency and
// damping, with the nozzle load reflected to the actuator.

#include "models/vehicle_params.h"

namespace lvlin {

/// Gains of a TVC small loop whose command response is the second order of
/// natural frequency omega (rad/s) and damping zeta with unit static gain,
/// for total reflected mass `mass` (kg), load stiffness `load_stiffness`
/// (N/m) and load damping `load_damping` (N s/m, the pivot damping reflected
/// to the actuator), rigid rod (see TvcLoopParams).
///
/// Proportional-integral (the default): the closed loop's third pole p is
/// placed on the zero -integral_gain / position_gain of the command path,
/// p = load_stiffness / (2 zeta omega mass), so that
///   stroke / cmd = omega^2 / (s^2 + 2 zeta omega s + omega^2)
/// exactly and the integral removes the static error against the spring
/// (load disturbances decay with p):
///   rate_gain = mass (2 zeta omega + p) - load_damping,
///   position_gain = (mass (omega^2 + 2 zeta omega p) - load_stiffness) / rate_gain,
///   integral_gain = mass omega^2 p / rate_gain.
/// Proportional (integral = false): the same poles without the integral,
///   rate_gain = 2 zeta omega mass - load_damping,
///   position_gain = (mass omega^2 - load_stiffness) / rate_gain,
/// with static gain 1 - load_stiffness / (mass omega^2).
TvcLoopParams DesignTvcLoop(double omega, double zeta, double mass, double load_stiffness,
                            double load_damping = 0, bool integral = true);

}  // namespace lvlin
