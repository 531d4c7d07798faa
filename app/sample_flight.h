#pragma once
// The nonlinear flight of a Monte Carlo sample: the dispersed vehicle flown
// from its initial time, and the peak magnitudes of chosen signals over a
// window of that flight, each against an optional limit. The linear
// verdicts say whether the frozen-time loops are stable with margin; the
// flight says what the dispersed vehicle does through the gust, with its
// saturations and its time-varying mass, thrust and modes.
//
//   [montecarlo.simulation]
//   t1_s = 35.0              # end of the flight (after initial.time_s)
//   window_start_s = 15.0    # peaks over [window_start_s, t1_s]; default initial.time_s
//   method = "dopri"         # adaptive Dormand-Prince 5(4) (default), or "rk4"
//   step_s = 0.001           # rk4's step; dopri's first step
//   peaks = ["aero.alpha", "q_alpha", "piston1.pos"]   # default: the set below
//   [montecarlo.simulation.limits]
//   "piston1.pos" = 0.12     # a peak above its limit fails the sample (the signal's unit)
//
// Peaks are of |value|, logged every 5 ms (models/simulation.h lands a step
// on every log time), of a signal or of each member of a group, or derived:
//   q_alpha          dynamic pressure x total angle of attack sqrt(alpha^2 +
//                    beta^2), Pa rad (the structural load indicator);
//   <p>pistonN.rate  the stroke rate, central differences of the logged
//                    stroke <p>pistonN.pos (one-sided at the window's ends), m/s.
// The default set is every one of these the plant has: aero.alpha,
// aero.beta, q_alpha, and per nozzle nozzle.pitch, nozzle.yaw, pistonN.pos,
// pistonN.rate, pistonN.force, nozzle.hinge_force.y/.z,
// nozzle.hinge_torque.y/.z, then gnc.pitch_error, gnc.yaw_error and every
// load station's bending_moment.y/.z.
//
// Outcome: "ok", or "diverged" with the integrator's message (a state that
// is no longer finite, or the adaptive step below its floor); a diverged
// flight fails the sample and its peaks are not a number.

#include <optional>
#include <string>
#include <vector>

#include "lib/errors.h"
#include "models/simulation.h"

namespace lvlin {

class LaunchVehiclePlant;
class TomlTable;

struct FlightRequest {
  double t1_s = 0.0;
  std::optional<double> window_start_s;
  SimulationOptions::Method method = SimulationOptions::Method::kDormandPrince;
  double step_s = 1e-3;
  std::vector<std::string> peaks;                       ///< as written; empty: the default set
  std::vector<InputLocation> peaks_where;               ///< one per entry of peaks
  std::vector<std::pair<std::string, double>> limits;   ///< peak name, limit
  std::vector<InputLocation> limits_where;
  InputLocation where;                                  ///< [montecarlo.simulation]
  InputLocation t1_where, window_where, step_where;     ///< its keys (the table's line when absent)
};

/// Reads [montecarlo.simulation] of the [montecarlo] table, if present.
/// InputError at the key for a non-positive step or limit, an unknown method.
std::optional<FlightRequest> ReadFlightRequest(const TomlTable& montecarlo);

/// The peak columns of `request` on `plant` (groups expanded, the default
/// set when none is named), after checking the times against the case's
/// initial time and every peak and limit name: InputError at its key, with
/// the closest known names.
std::vector<std::string> ResolvePeaks(const FlightRequest& request, const LaunchVehiclePlant& plant,
                                      double initial_time_s);

struct FlightOutcome {
  std::string status = "ok";   ///< "ok" or "diverged"
  std::string message;         ///< the divergence, or the limits exceeded
  std::vector<double> peaks;   ///< one per resolved peak, NaN when diverged
  bool pass = false;           ///< ok and every limit met
};

/// Flies `plant` from its initial state to request.t1_s and takes the peaks.
FlightOutcome FlySample(const LaunchVehiclePlant& plant, const FlightRequest& request,
                        const std::vector<std::string>& peaks);

/// What fixes the flight's results, for the campaign's identity.
std::string DescribeFlight(const FlightRequest& request);

}  // namespace lvlin
