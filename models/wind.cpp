#include "models/wind.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "lib/format_number.h"

namespace lvlin {

double OneCosineGustSpeed(const GustParams& g, double h) {
  const double half = 0.5 * g.thickness_m;
  if (!(g.thickness_m > 0.0) || std::abs(h - g.center_altitude_m) > half) return 0.0;
  return 0.5 * g.amplitude_m_s *
         (1.0 - std::cos(2.0 * std::numbers::pi * (h - g.center_altitude_m + half) / g.thickness_m));
}

Eigen::Vector3d WindVelocityFromDirection(double speed, double direction_deg) {
  const double psi = direction_deg * (std::numbers::pi / 180.0);
  return {0.0, -speed * std::sin(psi), -speed * std::cos(psi)};
}

WindField::WindField(std::vector<double> altitude_m, std::vector<double> speed_m_s,
                     std::vector<double> direction_deg, const InputLocation& where,
                     const std::vector<int>& point_lines) {
  if (speed_m_s.size() != altitude_m.size() || direction_deg.size() != altitude_m.size())
    throw InputError(where, "wind profile columns differ in length (" +
                                std::to_string(altitude_m.size()) + " altitudes, " +
                                std::to_string(speed_m_s.size()) + " speeds, " +
                                std::to_string(direction_deg.size()) + " directions)");
  CheckStrictlyIncreasing(altitude_m, where, point_lines);
  std::vector<double> east(altitude_m.size()), north(altitude_m.size());
  for (size_t i = 0; i < altitude_m.size(); ++i) {
    InputLocation at = where;
    if (i < point_lines.size()) at.line = point_lines[i];
    if (!std::isfinite(speed_m_s[i]) || speed_m_s[i] < 0.0)
      throw InputError(at, "wind speed must be finite and >= 0, got " + FormatNumber(speed_m_s[i]));
    if (!std::isfinite(direction_deg[i]))
      throw InputError(at, "wind direction must be finite, got " + FormatNumber(direction_deg[i]));
    const Eigen::Vector3d v = WindVelocityFromDirection(speed_m_s[i], direction_deg[i]);
    east[i] = v.y();
    north[i] = v.z();
  }
  east_ = Table1D(altitude_m, std::move(east), where, point_lines);
  north_ = Table1D(std::move(altitude_m), std::move(north), where, point_lines);
}

void WindField::SetGust(const GustParams& g, const InputLocation& where) {
  if (!std::isfinite(g.amplitude_m_s) || g.amplitude_m_s < 0.0)
    throw InputError(where, "gust amplitude must be finite and >= 0, got " + FormatNumber(g.amplitude_m_s));
  if (!std::isfinite(g.thickness_m) || !(g.thickness_m > 0.0))
    throw InputError(where, "gust thickness must be positive, got " + FormatNumber(g.thickness_m));
  if (!std::isfinite(g.center_altitude_m) || !std::isfinite(g.direction_deg))
    throw InputError(where, "gust altitude and direction must be finite");
  gust_ = g;
}

Eigen::Vector3d WindField::ProfileVelocityInertial(double h) const {
  if (east_.empty()) return Eigen::Vector3d::Zero();
  return {0.0, east_(h), north_(h)};
}

Eigen::Vector3d WindField::GustVelocityInertial(double h) const {
  if (!gust_) return Eigen::Vector3d::Zero();
  return WindVelocityFromDirection(OneCosineGustSpeed(*gust_, h), gust_->direction_deg);
}

Eigen::Vector3d WindField::VelocityInertial(double h) const {
  return ProfileVelocityInertial(h) + GustVelocityInertial(h);
}

}  // namespace lvlin
