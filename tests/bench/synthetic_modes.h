#pragma once
// Synthetic bending modes for the plant benchmarks: mass-normalised shapes of
// the VEGA-like vehicle's length and mass (cosine shapes, frequencies rising
// as k^2 from 4.5 Hz, damping 0.005, pivot and anchor amplitudes falling as
// 1/k^2) at the plant's stations and the vehicle's slices. The cost of an
// evaluation does not depend on the shapes. (bench_flexible.cpp builds the
// same data with its own copy of these two functions.)

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "lib/modal_data.h"
#include "models/vehicle_params.h"

namespace lvlin::bench {

using Stations = std::vector<std::pair<std::string, double>>;

/// The plant's stations of the VEGA-like vehicle, plus its slices if any.
inline Stations PlantStations(const VehicleCase& c) {
  Stations st = {{"pivot", 2.0}, {"piston1.anchor", 3.2}, {"piston2.anchor", 3.2}, {"imu", c.imu.station}};
  for (const auto& sl : c.aero.slices) st.emplace_back(sl.name, sl.station);
  return st;
}

/// per_plane modes in pitch and in yaw, one condition.
inline ModalData SyntheticModes(int per_plane, const Stations& stations, double length = 30.0,
                                double mass = 137000.0) {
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
      // locked nozzle (models/lv_nozzle_dynamics.h); plain cosines would not.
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

}  // namespace lvlin::bench
