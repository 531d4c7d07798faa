#pragma once
// Figures of the closed-loop time responses (app/closed_loop_response.h),
// one per input, a panel per output (two columns), through the report
// plotting code (app/plots.h RunGnuplotScript):
//
//   step_<input>     the linear model's unit-step response (solid) over the
//                    nonlinear model's small-step response divided by the
//                    step (dashed)
//   impulse_<input>  the linear model's unit-impulse response
//
// Time in seconds after the operating point's flight time. Responses per
// unit input; an angle per non-angle input (rad/(m/s)) is drawn in degrees,
// labelled (deg/(m/s)); angle per angle is rad/rad = deg/deg.

#include <filesystem>

#include "app/closed_loop_response.h"
#include "app/plots.h"

namespace lvlin {

/// The figures above into `dir` (which must exist); gnuplot problems come
/// back as warnings. Nothing for empty responses.
PlotResult PlotClosedLoopResponses(const ClosedLoopResponses& responses, const std::filesystem::path& dir,
                                   const PlotOptions& options = {});

}  // namespace lvlin
