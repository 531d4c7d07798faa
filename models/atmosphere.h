#pragma once
// Atmosphere: temperature, pressure, density and speed of sound against
// GEOMETRIC altitude above the launch site's reference level (metres).
//
// US Standard Atmosphere 1976 (NOAA-S/T 76-1562), 0 to 86 km geometric:
//   * geometric altitude z -> geopotential altitude H = r0 z / (r0 + z),
//     r0 = 6 356 766 m;
//   * seven layers in H with base heights 0, 11, 20, 32, 47, 51, 71 km' and
//     molecular-scale temperature gradients -6.5, 0, +1, +2.8, 0, -2.8,
//     -2.0 K/km', T0 = 288.15 K, p0 = 101 325 Pa;
//   * hydrostatic pressure, p = p_b (T_b / T)^(g0 M0 / (R* L)) in a gradient
//     layer, p = p_b exp(-g0 M0 (H - H_b) / (R* T_b)) in an isothermal one,
//     with g0 = 9.80665 m/s^2, M0 = 28.9644 kg/kmol, R* = 8314.32 J/(kmol K);
//   * rho = p M0 / (R* T_M), a = sqrt(gamma R* T_M / M0), gamma = 1.4.
// Reported temperature is the molecular-scale temperature T_M; it equals
// the kinetic temperature below 80 km and exceeds it by at most 0.042 % up
// to 86 km (density and speed of sound are exact in T_M). Below 0 m the first
// layer continues (the standard defines it down to -5 km); above 86 km the
// last layer continues (an extrapolation, not part of the standard).
//
// Launch-site table (Atmosphere::FromTable): measured temperature, pressure
// and density at geometric altitudes; temperature is interpolated linearly,
// pressure and density log-linearly (exact for an exponential profile);
// a = sqrt(gamma R T) with R = R*/M0. Outside the table's range the standard
// atmosphere's ratios continue from the nearest end point, so p(z) =
// p_end * p76(z) / p76(z_end) (same for T and rho): no jump, no clamp.

#include <vector>

#include "lib/errors.h"
#include "lib/table.h"

namespace lvlin {

struct AtmosphereSample {
  double temperature_K = 0;     ///< molecular-scale temperature (see above)
  double pressure_Pa = 0;       ///< static pressure
  double density_kg_m3 = 0;     ///< density
  double speed_of_sound_m_s = 0;
};

/// US 1976 constants, exposed for tests and for other blocks.
namespace us1976 {
inline constexpr double kEarthRadius_m = 6356766.0;       ///< r0
inline constexpr double kG0_m_s2 = 9.80665;               ///< g0
inline constexpr double kGasConstant_J_kmolK = 8314.32;   ///< R*
inline constexpr double kMolarMass_kg_kmol = 28.9644;     ///< M0
inline constexpr double kGamma = 1.4;                     ///< ratio of specific heats
inline constexpr double kAirGasConstant_J_kgK = kGasConstant_J_kmolK / kMolarMass_kg_kmol;
/// Geopotential altitude (m') of a geometric altitude (m).
double GeopotentialAltitude(double geometric_altitude_m);
}  // namespace us1976

class Atmosphere {
 public:
  /// The US Standard Atmosphere 1976 (the default-constructed atmosphere).
  Atmosphere() = default;
  static Atmosphere UsStandard1976() { return Atmosphere(); }
  /// A launch-site table: geometric altitude (m, strictly increasing) with
  /// temperature (K), pressure (Pa) and density (kg/m^3), all positive.
  /// Throws InputError at `where` (line of the offending point when
  /// `point_lines` has one per point) otherwise.
  static Atmosphere FromTable(std::vector<double> geometric_altitude_m,
                              std::vector<double> temperature_K, std::vector<double> pressure_Pa,
                              std::vector<double> density_kg_m3, const InputLocation& where = {},
                              const std::vector<int>& point_lines = {});

  AtmosphereSample At(double geometric_altitude_m) const;
  /// True for the standard atmosphere, false for a site table.
  bool is_standard() const { return altitude_m_.empty(); }

  /// The standard atmosphere at a GEOPOTENTIAL altitude (m'), for tests
  /// against tables printed in geopotential altitude.
  static AtmosphereSample UsStandard1976AtGeopotential(double geopotential_altitude_m);

 private:
  std::vector<double> altitude_m_;  // empty: standard atmosphere
  Table1D temperature_K_, log_pressure_, log_density_;
};

}  // namespace lvlin
