#pragma once
// Modal data of a free-free uniform beam for the flexible-plant tests and
// benchmarks: length L, mass m, lateral modes in both planes, shapes at
// named stations, mass-normalised (phi^T M phi = 1).
//
// Free-free Euler-Bernoulli beam (any structural-dynamics text, e.g.
// Blevins, "Formulas for Natural Frequency and Mode Shape", table 8-1):
//   phi_k(xi) = cosh(b xi) + cos(b xi) - s (sinh(b xi) + sin(b xi)),
//   s = (cosh b - cos b) / (sinh b - sin b),   xi = station / L,
//   b_1..4 = 4.730040745, 7.853204624, 10.995607838, 14.137165491,
//   omega_k proportional to b_k^2,
// normalised here numerically so that m * integral_0^1 phi^2 dxi = 1. The
// modes are orthogonal to the rigid translation and rotation of the beam
// (mean axes), as the plant assumes.

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "lib/modal_data.h"

namespace lvlin::testing {

inline double FreeFreeBeta(int k) {
  static const double b[] = {4.730040745, 7.853204624, 10.995607838, 14.137165491};
  return k < 4 ? b[k] : (2 * k + 3) * M_PI / 2;
}

/// Unnormalised shape and its derivative d/dxi of free-free mode k (0-based).
inline std::pair<double, double> FreeFreeShape(int k, double xi) {
  const double b = FreeFreeBeta(k);
  const double s = (std::cosh(b) - std::cos(b)) / (std::sinh(b) - std::sin(b));
  const double bx = b * xi;
  const double phi = std::cosh(bx) + std::cos(bx) - s * (std::sinh(bx) + std::sin(bx));
  const double dphi = b * (std::sinh(bx) - std::sin(bx) - s * (std::cosh(bx) + std::cos(bx)));
  return {phi, dphi};
}

struct BeamSpec {
  double length_m = 30.0;
  double mass_kg = 137000.0;
  double first_freq_hz = 4.5;      ///< pitch plane; higher modes by b_k^2
  double yaw_freq_factor = 1.03;   ///< yaw-plane frequencies = factor * pitch
  double damping_ratio = 0.005;
  int modes_per_plane = 3;
};

/// One flight condition of the beam at the named stations (name, station m).
inline ModalCondition BeamCondition(const BeamSpec& spec, const std::vector<std::pair<std::string, double>>& stations,
                                    double flight_time_s) {
  ModalCondition c;
  c.flight_time_s = flight_time_s;
  c.source = "free-free beam";
  const double b1 = FreeFreeBeta(0);
  for (int plane = 0; plane < 2; ++plane)
    for (int k = 0; k < spec.modes_per_plane; ++k) {
      // Normalisation: m * integral phi^2 dxi = 1 (Simpson, 2000 intervals).
      const int N = 2000;
      double integral = 0;
      for (int j = 0; j <= N; ++j) {
        const double w = (j == 0 || j == N) ? 1 : (j % 2 ? 4 : 2);
        const double p = FreeFreeShape(k, double(j) / N).first;
        integral += w * p * p;
      }
      integral /= 3.0 * N;
      const double scale = 1.0 / std::sqrt(spec.mass_kg * integral);
      BendingMode m;
      m.plane = plane == 0 ? BendingPlane::kPitch : BendingPlane::kYaw;
      m.name = std::string(plane == 0 ? "pitch" : "yaw") + std::to_string(k + 1);
      const double b = FreeFreeBeta(k);
      m.omega_rad_s = 2 * M_PI * spec.first_freq_hz * (b * b) / (b1 * b1) * (plane == 0 ? 1.0 : spec.yaw_freq_factor);
      m.damping_ratio = spec.damping_ratio;
      m.displacement.resize(static_cast<Eigen::Index>(stations.size()));
      m.slope.resize(static_cast<Eigen::Index>(stations.size()));
      for (std::size_t s = 0; s < stations.size(); ++s) {
        const auto [phi, dphi] = FreeFreeShape(k, stations[s].second / spec.length_m);
        m.displacement(static_cast<Eigen::Index>(s)) = scale * phi;
        m.slope(static_cast<Eigen::Index>(s)) = scale * dphi / spec.length_m;
      }
      c.modes.push_back(std::move(m));
    }
  return c;
}

/// Modal data with the given stations at the given flight times; the beam's
/// frequencies scaled by freq_factor[k] at condition k (1 if not given).
inline ModalData BeamModalData(const BeamSpec& spec, const std::vector<std::pair<std::string, double>>& stations,
                               const std::vector<double>& times = {0.0},
                               const std::vector<double>& freq_factor = {}) {
  ModalData d;
  for (const auto& s : stations) d.stations.push_back(s.first);
  for (std::size_t k = 0; k < times.size(); ++k) {
    ModalCondition c = BeamCondition(spec, stations, times[k]);
    const double f = k < freq_factor.size() ? freq_factor[k] : 1.0;
    for (BendingMode& m : c.modes) m.omega_rad_s *= f;
    d.conditions.push_back(std::move(c));
  }
  return d;
}

/// The stations the plant needs for the VEGA-like reference vehicle
/// (tests/utilities/test_vehicle.h): pivot 2 m, anchors 3.2 m, IMU 26 m.
inline std::vector<std::pair<std::string, double>> PlantStations(double imu_station = 26.0) {
  return {{"pivot", 2.0}, {"piston1.anchor", 3.2}, {"piston2.anchor", 3.2}, {"imu", imu_station}};
}

/// Makes the anchor shapes the rigid continuation of the pivot section
/// (a rigid aft skirt between pivot and anchors): displacement d_P + (s_A -
/// s_P) g_P, slope g_P. Stations as PlantStations (pivot 0, anchors 1, 2).
inline void RigidAftSkirt(ModalData& d, double pivot_station = 2.0, double anchor_station = 3.2) {
  for (ModalCondition& c : d.conditions)
    for (BendingMode& m : c.modes)
      for (int a : {1, 2}) {
        m.displacement(a) = m.displacement(0) + (anchor_station - pivot_station) * m.slope(0);
        m.slope(a) = m.slope(0);
      }
}

}  // namespace lvlin::testing
