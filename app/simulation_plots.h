#pragma once
// Time histories of a nonlinear simulation (models/simulation.h), drawn by
// gnuplot through the plotting code of the reports (app/plots.h
// RunGnuplotScript) from the signals.csv that WriteSimulationCsv wrote into
// the same folder:
//
//   attitude     pitch and yaw, actual (body.pitch, body.yaw) against desired
//                (gnc.pitch_ref, gnc.yaw_ref), deg; one panel per axis
//   pistons      each piston's stroke against its command (pistonN.pos,
//                pistonN.cmd), mm; one panel per piston (per nozzle with
//                several nozzles)
//   alpha_local  local angle of attack and sideslip of the chosen slices
//                (sliceNN.alpha_local, .beta_local, labelled with the
//                station), with the whole-vehicle aero.alpha / aero.beta, deg
//   hinge        hinge constraint loads of the LV on each nozzle at its pivot,
//                B axes: axial force, lateral forces (kN), torques (kN m)
//   modes        modal coordinates mode.<name>.eta, sqrt(kg) m
//
// Only the signals the result has are drawn; a figure none of whose signals
// was logged is left out. Legends are signal names as they are (terminals
// are noenhanced: `nozzle.hinge_torque.y` has no subscript).
//
// Also writes <dir>/plots.gp, the same script with the data and output
// files named relative to `dir`, so `cd DIR && gnuplot plots.gp` redraws
// every figure after the folder has moved (e.g. from a staging folder).

#include <filesystem>
#include <string>
#include <vector>

#include "app/plots.h"
#include "models/simulation.h"

namespace lvlin {

/// A slice whose local angles are drawn.
struct PlottedSlice {
  std::string name;  ///< e.g. "slice07"
  double station_m = 0;
};

struct SimulationPlotOptions {
  PlotOptions plot{true, true, 1200, 800, {}};
  std::vector<PlottedSlice> slices;
};

/// Draws the figures above into `dir` (which holds signals.csv) and writes
/// dir/plots.gp. Gnuplot problems come back as warnings (app/plots.h).
PlotResult PlotSimulation(const SimulationResult& result, const std::filesystem::path& dir,
                          const SimulationPlotOptions& options = {});

/// Up to `count` slices spread evenly along the vehicle (the first and the
/// last included), in station order.
std::vector<PlottedSlice> SpreadSlices(const std::vector<PlottedSlice>& all, int count = 5);

}  // namespace lvlin
