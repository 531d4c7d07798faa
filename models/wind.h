#pragma once
// Horizontal wind against geometric altitude: a steady profile plus an
// optional 1-cosine gust.
//
// Frame: inertial launch-site frame I, x up (local vertical), y east,
// z north (docs/design.md). The wind has no vertical component.
//
// Direction convention: METEOROLOGICAL. `direction_deg` is the direction the
// wind blows FROM, measured clockwise from north seen from above: 0 deg a
// north wind (air moving south, -z), 90 deg an east wind (air moving west,
// -y). The air velocity of a wind of speed V from direction psi is
//     v_I = [0, -V sin(psi), -V cos(psi)]      (x up, y east, z north).
//
// Profile: speed (m/s) and direction (deg) at altitudes; the profile is
// converted to east/north components at its points and the components are
// interpolated linearly (so a direction change through north does not wrap
// through south), clamped outside the altitude range.
//
// Gust (1-cosine): of amplitude A (m/s) centred at altitude h0 with thickness
// d (the full altitude extent of the gust), blowing from direction psi_g:
//     V_g(h) = A/2 (1 - cos(2 pi (h - h0 + d/2) / d))   for |h - h0| <= d/2,
//     V_g(h) = 0                                          otherwise,
// so V_g = A at h = h0 and V_g and dV_g/dh vanish at both edges. The gust adds
// to the profile.

#include <Eigen/Dense>
#include <optional>
#include <vector>

#include "lib/errors.h"
#include "lib/table.h"

namespace lvlin {

struct GustParams {
  double amplitude_m_s = 0;      ///< peak speed A (m/s), >= 0
  double center_altitude_m = 0;  ///< h0, geometric (m)
  double thickness_m = 0;        ///< d, full extent in altitude (m), > 0
  double direction_deg = 0;      ///< direction the gust blows FROM, clockwise from north (deg)
};

/// Speed of the 1-cosine gust at geometric altitude h (m/s); 0 outside.
double OneCosineGustSpeed(const GustParams& gust, double geometric_altitude_m);

/// Air velocity in frame I (m/s) of a wind of `speed_m_s` blowing FROM
/// `direction_deg` (meteorological, clockwise from north).
Eigen::Vector3d WindVelocityFromDirection(double speed_m_s, double direction_deg);

class WindField {
 public:
  /// Calm air.
  WindField() = default;
  /// A profile of speed (m/s, >= 0) and direction (deg FROM) at strictly
  /// increasing geometric altitudes (m). Throws InputError at `where` (line of
  /// the offending point when given) on unsorted altitudes, negative speeds
  /// or non-finite values.
  WindField(std::vector<double> altitude_m, std::vector<double> speed_m_s,
            std::vector<double> direction_deg, const InputLocation& where = {},
            const std::vector<int>& point_lines = {});

  /// Adds (replaces) the 1-cosine gust. Throws InputError at `where` for a
  /// negative amplitude or a non-positive thickness.
  void SetGust(const GustParams& gust, const InputLocation& where = {});
  const std::optional<GustParams>& gust() const { return gust_; }

  /// Air velocity in frame I (x up, y east, z north), m/s: profile + gust.
  Eigen::Vector3d VelocityInertial(double geometric_altitude_m) const;
  /// Profile part only (no gust).
  Eigen::Vector3d ProfileVelocityInertial(double geometric_altitude_m) const;
  /// Gust part only.
  Eigen::Vector3d GustVelocityInertial(double geometric_altitude_m) const;
  /// Horizontal speed |v_I| (m/s), profile + gust.
  double Speed(double geometric_altitude_m) const {
    return VelocityInertial(geometric_altitude_m).norm();
  }

  bool calm() const { return east_.empty() && !gust_; }

 private:
  Table1D east_, north_;  // air velocity components (m/s) against altitude
  std::optional<GustParams> gust_;
};

}  // namespace lvlin
