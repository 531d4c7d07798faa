#include "models/bending_modes.h"

#include <stdexcept>

#include "lib/errors.h"

namespace lvlin {

BendingModes::BendingModes(ModalCondition condition, std::vector<std::string> stations) {
  condition_ = std::move(condition);
  stations_ = std::move(stations);
  Fill();
}

void BendingModes::Assign(const ModalCondition& condition, const std::vector<std::string>& stations) {
  condition_ = condition;  // element-wise: the vectors keep their storage
  if (stations_ != stations) stations_ = stations;
  Fill();
}

void BendingModes::Fill() {
  const int n = num_modes();
  omega_.resize(n);
  zeta_.resize(n);
  const auto ns = static_cast<Eigen::Index>(stations_.size());
  for (int i = 0; i < n; ++i) {
    const BendingMode& m = condition_.modes[static_cast<std::size_t>(i)];
    if (m.displacement.size() != ns || m.slope.size() != ns)
      throw std::invalid_argument("BendingModes: mode '" + m.name + "' has shapes for " +
                                  std::to_string(m.displacement.size()) + " stations, not " + std::to_string(ns));
    omega_(i) = m.omega_rad_s;
    zeta_(i) = m.damping_ratio;
  }
  shapes_.resize(stations_.size());
  for (Eigen::Index s = 0; s < ns; ++s) {
    StationModalShape& sh = shapes_[static_cast<std::size_t>(s)];
    sh.displacement.setZero(3, n);  // storage reused when n is unchanged
    sh.rotation.setZero(3, n);
    for (int i = 0; i < n; ++i) {
      const BendingMode& m = condition_.modes[static_cast<std::size_t>(i)];
      if (m.plane == BendingPlane::kPitch) {
        sh.displacement(2, i) = m.displacement(s);  // along z_B
        sh.rotation(1, i) = -m.slope(s);            // theta_y = -dw_z/dx
      } else {
        sh.displacement(1, i) = m.displacement(s);  // along y_B
        sh.rotation(2, i) = m.slope(s);             // theta_z = +dw_y/dx
      }
    }
  }
}

const StationModalShape& BendingModes::At(std::string_view station) const {
  for (std::size_t s = 0; s < stations_.size(); ++s)
    if (stations_[s] == station) return shapes_[s];
  std::string known;
  for (const auto& s : stations_) known += (known.empty() ? "" : ", ") + s;
  throw InputError({condition_.source, std::nullopt, std::string(station)},
                   "the modal data give no shape at this station (modes.stations: " + known + ")");
}

Eigen::VectorXd BendingModes::GeneralizedForce(const StationModalShape& shape, const Eigen::Vector3d& force_B,
                                               const Eigen::Vector3d& moment_B) {
  return shape.displacement.transpose() * force_B + shape.rotation.transpose() * moment_B;
}

Eigen::VectorXd BendingModes::Acceleration(const Eigen::VectorXd& eta, const Eigen::VectorXd& eta_dot,
                                           const Eigen::VectorXd& generalized_force) const {
  return generalized_force - (2.0 * zeta_.cwiseProduct(omega_)).cwiseProduct(eta_dot) -
         omega_.cwiseAbs2().cwiseProduct(eta);
}

}  // namespace lvlin
