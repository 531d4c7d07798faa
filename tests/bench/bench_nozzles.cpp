// Cost of one plant evaluation against the number of gimballed nozzles K
// (models/lv_nozzle_dynamics.h, "Operation count"): the heavy lifter of
// cases/heavy_lift.toml with its core nozzle and K - 1 booster nozzles on a
// ring 3.5 m off the axis (K = 1, 2, 3, 5, 9, 17), at a fixed 50 bending
// modes per plane (synthetic mass-normalised shapes at every nozzle's pivot
// and anchors), Schur complement against dense Cholesky, both derivatives
// compared; then the rigid vehicle. Prints the per-evaluation times and the
// fitted log-log slope of time against K.
//
// Run from the source folder: build/tests/bench_nozzles [cases/heavy_lift.toml]
// (Release build, LVLIN_BUILD_BENCH on).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "lib/modal_data.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "tests/bench/plant_timing.h"

namespace {

using lvlin::BendingMode;
using lvlin::BendingPlane;
using lvlin::LaunchVehiclePlant;
using lvlin::ModalCondition;
using lvlin::ModalData;
using lvlin::NozzleAssemblyParams;
using lvlin::VehicleCase;
using lvlin::bench::Clock;
using lvlin::bench::EvalTiming;
using lvlin::bench::Seconds;
using lvlin::bench::Slope;
using lvlin::bench::TimeEvaluations;

// The heavy lifter with K nozzles: the case's core, then boosters cloned from
// its booster1 on a ring of radius 3.5 m (pistons moved with the pivot).
VehicleCase WithNozzles(const VehicleCase& base, int K) {
  VehicleCase c = base;
  c.nozzles.resize(1);
  const NozzleAssemblyParams& booster = base.nozzles[1];
  const Eigen::Vector3d p0(booster.nozzle.pivot_station, booster.nozzle.pivot_y, booster.nozzle.pivot_z);
  for (int j = 1; j < K; ++j) {
    NozzleAssemblyParams b = booster;
    b.name = "booster" + std::to_string(j);
    const double phi = 2 * std::numbers::pi * (j - 1) / (K - 1);
    const Eigen::Vector3d p(p0.x(), 3.5 * std::cos(phi), 3.5 * std::sin(phi));
    b.nozzle.pivot_y = p.y();
    b.nozzle.pivot_z = p.z();
    for (auto& piston : b.pistons) {
      piston.anchor += p - p0;
      piston.attach += p - p0;
    }
    c.nozzles.push_back(std::move(b));
  }
  c.gnc.mixing.resize(0, 0);
  return c;
}

// Synthetic modes of a 45 m, 600 t beam: cosines, frequencies rising as k^2
// from 2 Hz; at the nozzles' stations (pivots and anchors) the amplitude
// falls as 1/(k+1)^2 / sqrt(K) so that every nozzle's coupling stays below
// its inertia (see bench_flexible.cpp).
ModalData SyntheticModes(const VehicleCase& c, int per_plane) {
  std::vector<std::pair<std::string, double>> st;
  for (const NozzleAssemblyParams& n : c.nozzles) {
    st.emplace_back(n.name + ".pivot", n.nozzle.pivot_station);
    st.emplace_back(n.name + ".piston1.anchor", n.pistons[0].anchor.x());
    st.emplace_back(n.name + ".piston2.anchor", n.pistons[1].anchor.x());
  }
  const std::size_t nozzle_stations = st.size();
  st.emplace_back("imu", c.imu.station);
  ModalData d;
  for (const auto& s : st) d.stations.push_back(s.first);
  ModalCondition cond;
  cond.source = "synthetic";
  const double length = 45.0, mass = 6.0e5;
  const auto ns = static_cast<Eigen::Index>(st.size());
  const double nozzle_scale = 1.0 / std::sqrt(static_cast<double>(c.nozzles.size()));
  for (int plane = 0; plane < 2; ++plane)
    for (int k = 0; k < per_plane; ++k) {
      BendingMode m;
      m.plane = plane == 0 ? BendingPlane::kPitch : BendingPlane::kYaw;
      m.name = std::string(plane == 0 ? "pitch" : "yaw") + std::to_string(k + 1);
      m.omega_rad_s = 2 * std::numbers::pi * 2.0 * (k + 1) * (k + 1) * (plane == 0 ? 1.0 : 1.03);
      m.damping_ratio = 0.005;
      m.displacement.resize(ns);
      m.slope.resize(ns);
      const double kk = (k + 2) * std::numbers::pi / length;
      for (Eigen::Index s = 0; s < ns; ++s) {
        const double x = st[static_cast<std::size_t>(s)].second;
        const bool at_nozzle = static_cast<std::size_t>(s) < nozzle_stations;
        const double a = std::sqrt(2.0 / mass) * (at_nozzle ? nozzle_scale / ((k + 1.0) * (k + 1.0)) : 1.0);
        m.displacement(s) = a * std::cos(kk * x);
        m.slope(s) = -a * kk * std::sin(kk * x);
      }
      cond.modes.push_back(std::move(m));
    }
  d.conditions.push_back(std::move(cond));
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string case_file = argc > 1 ? argv[1] : "cases/heavy_lift.toml";
  const VehicleCase base = lvlin::LoadCase(case_file);
  const int per_plane = 50;
  for (bool flexible : {true, false}) {
    if (flexible)
      std::printf("Per plant evaluation, %d modes per plane, dense Cholesky vs Schur complement\n", per_plane);
    else
      std::printf("Per plant evaluation, rigid vehicle (one LDLT of the 6 + 2K rigid block)\n");
    std::printf("%4s %8s %14s %14s %12s %12s\n", "K", "states", "dense (s)", "schur (s)", "schur/dense",
                "max rel diff");
    std::vector<double> ks, td, ts;
    for (int K : {1, 2, 3, 5, 9, 17}) {
      VehicleCase c = WithNozzles(base, K);
      if (flexible) c.modes = std::make_shared<const ModalData>(SyntheticModes(c, per_plane));
      c.model.formulation = lvlin::ModelParams::Formulation::kSchur;
      const LaunchVehiclePlant schur(c);
      c.model.formulation = lvlin::ModelParams::Formulation::kDense;
      const LaunchVehiclePlant dense(c);
      Eigen::VectorXd dx(schur.num_tangent());
      const Eigen::VectorXd s = schur.tangent_scale(schur.InitialState());
      for (int i = 0; i < dx.size(); ++i) dx(i) = 0.3 * s(i) * std::sin(1.0 + i);
      const Eigen::VectorXd x = schur.Retract(schur.InitialState(), dx);
      const EvalTiming a = TimeEvaluations(dense, x, 0.3);
      const EvalTiming b = TimeEvaluations(schur, x, 0.3);
      const double diff = (a.xdot - b.xdot).cwiseAbs().maxCoeff() / a.xdot.cwiseAbs().maxCoeff();
      std::printf("%4d %8d %14.4e %14.4e %12.4f %12.2e\n", K, schur.num_states(), a.seconds, b.seconds,
                  b.seconds / a.seconds, diff);
      std::fflush(stdout);
      ks.push_back(K);
      td.push_back(a.seconds);
      ts.push_back(b.seconds);
    }
    std::printf("fitted log-log slope of time vs K (1 to 17): dense %.2f, schur %.2f\n", Slope(ks, td),
                Slope(ks, ts));
    std::printf("from K = 3 on:                            dense %.2f, schur %.2f\n\n",
                Slope({ks.begin() + 2, ks.end()}, {td.begin() + 2, td.end()}),
                Slope({ks.begin() + 2, ks.end()}, {ts.begin() + 2, ts.end()}));
  }
  return 0;
}
