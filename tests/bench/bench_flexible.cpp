// Cost of the flexible launcher plant (models/launch_vehicle_plant.h).
//
// 1. Per model evaluation, the two solutions of Kane's bordered mass matrix
//    (models/lv_nozzle_dynamics.h): the dense Cholesky of the whole
//    (8 + n)^2 matrix (O(n^3)) against the Schur complement of the identity
//    modal block (O(n)), at 10, 50, 200, 1000 and 2000 modes per plane, with
//    the ratio and the log-log slope of each fitted over the sizes. The
//    state is a perturbed lift-off state; both derivatives are compared.
// 2. Trim and linearisation (central differences, the case's [analysis]
//    inputs, outputs and openings) of cases/liftoff.toml (3 modes per plane)
//    and of the same vehicle with 50 modes per plane.
//
// Modal data for the sizes: mass-normalised shapes of the VEGA-like vehicle's
// length and mass, synthetic (cosine shapes, frequencies rising as k^2 from
// 4.5 Hz, damping 0.005, pivot amplitudes falling as 1/k^2): the cost does
// not depend on the shapes.
//
// Run from the source folder: build/tests/bench_flexible [cases/liftoff.toml]
// (Release build, LVLIN_BUILD_BENCH on). Prints two tables.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "app/case_file.h"
#include "app/run_case.h"
#include "linearize/linearize.h"
#include "linearize/trim.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "tests/bench/plant_timing.h"
#include "tests/utilities/test_vehicle.h"

namespace {

using lvlin::BendingMode;
using lvlin::BendingPlane;
using lvlin::LaunchVehiclePlant;
using lvlin::ModalCondition;
using lvlin::ModalData;
using lvlin::VehicleCase;

using lvlin::bench::Clock;
using lvlin::bench::EvalTiming;
using lvlin::bench::Seconds;
using lvlin::bench::Slope;
using lvlin::bench::TimeEvaluations;

using Stations = std::vector<std::pair<std::string, double>>;

// The plant's stations of the VEGA-like vehicle, plus its slices if any.
Stations PlantStations(const VehicleCase& c) {
  Stations st = {{"pivot", 2.0}, {"piston1.anchor", 3.2}, {"piston2.anchor", 3.2}, {"imu", c.imu.station}};
  for (const auto& sl : c.aero.slices) st.emplace_back(sl.name, sl.station);
  return st;
}

ModalData SyntheticModes(int per_plane, const Stations& stations, double length = 30.0, double mass = 137000.0) {
  ModalData d;
  for (const auto& s : stations) d.stations.push_back(s.first);
  ModalCondition c;
  c.source = "synthetic";
  const auto ns = static_cast<Eigen::Index>(stations.size());
  for (int plane = 0; plane < 2; ++plane)
    for (int k = 0; k < per_plane; ++k) {
      BendingMode m;
      m.plane = plane == 0 ? BendingPlane::kPitch : BendingPlane::kYaw;
      m.name = std::string(plane == 0 ? "pitch" : "yaw") + std::to_string(k + 1);
      m.omega_rad_s = 2 * std::numbers::pi * 4.5 * (k + 1) * (k + 1) * (plane == 0 ? 1.0 : 1.03);
      m.damping_ratio = 0.005;
      m.displacement.resize(ns);
      m.slope.resize(ns);
      const double kk = (k + 2) * std::numbers::pi / length;
      // Pivot and anchors (stations 0-2) at 1/(k+1)^2 of the amplitude: the
      // nozzle's coupling sum_k (J_p g_k + m l d_k)^2 must stay below its
      // inertia J_p, as it does for modal data of a structure that holds the
      // locked nozzle (lv_nozzle_dynamics.h); plain cosines would not.
      for (Eigen::Index s = 0; s < ns; ++s) {
        const double x = stations[static_cast<std::size_t>(s)].second;
        const double a = std::sqrt(2.0 / mass) * (s < 3 ? 1.0 / ((k + 1.0) * (k + 1.0)) : 1.0);
        m.displacement(s) = a * std::cos(kk * x);
        m.slope(s) = -a * kk * std::sin(kk * x);
      }
      c.modes.push_back(std::move(m));
    }
  d.conditions.push_back(std::move(c));
  return d;
}

void TimeLinearisation(const char* what, const VehicleCase& c, const lvlin::AnalysisRequest& a) {
  const auto t0 = Clock::now();
  const LaunchVehiclePlant plant(c);
  const lvlin::TrimResult tr = lvlin::Trim(plant, a.flight_time, plant.InitialState(), lvlin::LauncherTrimProblem(plant));
  const auto t1 = Clock::now();
  lvlin::LinearizationRequest req;
  req.inputs = a.inputs;
  req.outputs = a.outputs;
  req.openings = a.openings;
  const lvlin::TaylorApproximation ta = lvlin::FirstOrderTaylorApproximation(plant, tr.point, req);
  const auto t2 = Clock::now();
  std::printf("%-34s %6d %6d %8ld %10.1f %8ld %10.1f\n", what, plant.num_modes(), ta.model.num_states(),
              tr.evaluations, 1e3 * Seconds(t0, t1), ta.evaluations, 1e3 * Seconds(t1, t2));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string case_file = argc > 1 ? argv[1] : "cases/liftoff.toml";
  std::printf("Per evaluation of the plant, dense Cholesky vs Schur complement\n");
  std::printf("%8s %8s %14s %14s %10s %12s\n", "modes/pl", "states", "dense (s)", "schur (s)", "schur/dense",
              "max rel diff");
  std::vector<double> ns, td, ts;
  for (int per_plane : {10, 50, 200, 1000, 2000}) {
    VehicleCase c = lvlin::testing::TestVehicle();
    c.modes = std::make_shared<const ModalData>(SyntheticModes(per_plane, PlantStations(c)));
    const LaunchVehiclePlant schur(c);
    c.model.formulation = lvlin::ModelParams::Formulation::kDense;
    const LaunchVehiclePlant dense(c);
    Eigen::VectorXd dx = Eigen::VectorXd::Constant(schur.num_tangent(), 0.0);
    const Eigen::VectorXd s = schur.tangent_scale(schur.InitialState());
    for (int i = 0; i < dx.size(); ++i) dx(i) = 0.3 * s(i) * std::sin(1.0 + i);
    const Eigen::VectorXd x = schur.Retract(schur.InitialState(), dx);
    const double budget = per_plane >= 1000 ? 0.0 : 0.5;  // one evaluation at the big sizes
    const EvalTiming a = TimeEvaluations(dense, x, budget);
    const EvalTiming b = TimeEvaluations(schur, x, 0.5);
    const double diff = (a.xdot - b.xdot).cwiseAbs().maxCoeff() / a.xdot.cwiseAbs().maxCoeff();
    std::printf("%8d %8d %14.4e %14.4e %10.4f %12.2e\n", per_plane, schur.num_states(), a.seconds, b.seconds,
                b.seconds / a.seconds, diff);
    std::fflush(stdout);
    ns.push_back(2.0 * per_plane);
    td.push_back(a.seconds);
    ts.push_back(b.seconds);
  }
  std::printf("fitted log-log slope of time vs modes: dense %.2f, schur %.2f\n", Slope(ns, td), Slope(ns, ts));
  // The slope from 200 modes per plane on, where the fixed rigid-body cost
  // no longer dominates.
  std::printf("from 200 modes per plane on:          dense %.2f, schur %.2f\n\n",
              Slope({ns.begin() + 2, ns.end()}, {td.begin() + 2, td.end()}),
              Slope({ns.begin() + 2, ns.end()}, {ts.begin() + 2, ts.end()}));

  std::printf("Trim and linearisation (central differences)\n");
  std::printf("%-34s %6s %6s %8s %10s %8s %10s\n", "case", "modes", "states", "trim ev", "trim (ms)", "lin ev",
              "lin (ms)");
  const lvlin::CaseFile file = lvlin::LoadCaseFile(case_file);
  const VehicleCase& liftoff = file.vehicle;
  TimeLinearisation("cases/liftoff.toml", liftoff, file.analysis);
  VehicleCase fifty = liftoff;
  fifty.modes = std::make_shared<const ModalData>(SyntheticModes(50, PlantStations(fifty)));
  TimeLinearisation("liftoff, 50 modes per plane", fifty, file.analysis);
  VehicleCase dense50 = fifty;
  dense50.model.formulation = lvlin::ModelParams::Formulation::kDense;
  TimeLinearisation("liftoff, 50 modes per plane, dense", dense50, file.analysis);
  return 0;
}
