#pragma once
// Lateral bending modes of the launcher at one flight time, in the form the
// coupled rigid-elastic equations use: elastic displacement and rotation at a
// station, generalised forces of point loads, and the modal equations.
//
// Modal coordinates eta (n, one per mode, mass-normalised, lib/modal_data.h).
// At a station s the elastic motion in body axes B is
//     u_el(s)     = Phi_u(s) eta          3-vector, m   (x component 0)
//     theta_el(s) = Phi_theta(s) eta      3-vector small rotation, rad
// with, for mode i (columns of the 3 x n matrices),
//     pitch plane: Phi_u = (0, 0, d_i(s)),  Phi_theta = (0, -g_i(s), 0)
//     yaw plane:   Phi_u = (0, d_i(s), 0),  Phi_theta = (0, 0, +g_i(s))
// where d_i is the modal displacement and g_i = dw/dx_B the modal slope
// (right-hand rule: a cross-section rotated by theta_y tilts the axis towards
// -z_B). A sensor at s sees the rigid attitude plus theta_el(s), and rates
// plus Phi_theta(s) eta_dot.
//
// Virtual work of a force F and a moment M (both in B, N and N*m) applied at
// s gives the generalised force
//     Q = Phi_u(s)^T F + Phi_theta(s)^T M            (n), N*m per unit eta
// and the modal equations, mass-normalised, are
//     eta'' + 2 zeta omega eta' + omega^2 eta = Q.
// With G7's normalisation (d = 1 at the pivot, generalised mass M_i) this is
// G7 Eq. 28: q'' + 2 zeta omega q' + omega^2 q = F_lateral(pivot) / M_i with
// q = eta / sqrt(M_i).
//
// Station names: the plant asks for the stations it uses by name; lvlin's
// cases use "pivot", "piston1.anchor", "piston2.anchor", "imu", "gyro2" and
// "slice01".."sliceNN" (the [modes] stations list of the case).

#include <Eigen/Dense>
#include <string>
#include <string_view>
#include <vector>

#include "lib/modal_data.h"

namespace lvlin {

/// Elastic shape matrices at one station (3 x num_modes each).
struct StationModalShape {
  Eigen::Matrix<double, 3, Eigen::Dynamic> displacement;  ///< Phi_u, m per unit eta
  Eigen::Matrix<double, 3, Eigen::Dynamic> rotation;      ///< Phi_theta, rad per unit eta
};

class BendingModes {
 public:
  /// Zero modes: the rigid vehicle.
  BendingModes() = default;
  /// The modes of `condition` (e.g. ModalInterpolator::At(t)) given at
  /// `stations` (the ModalData station list, same order as the shapes).
  BendingModes(ModalCondition condition, std::vector<std::string> stations);
  /// As the constructor, reusing this object's storage (no allocation for
  /// the shapes when the mode and station counts are unchanged).
  void Assign(const ModalCondition& condition, const std::vector<std::string>& stations);

  int num_modes() const { return static_cast<int>(condition_.modes.size()); }
  const ModalCondition& condition() const { return condition_; }
  const std::vector<std::string>& stations() const { return stations_; }

  /// Shapes at a named station. Throws InputError naming the station and the
  /// known ones when the modal data do not give it.
  const StationModalShape& At(std::string_view station) const;
  /// Shapes at stations()[index] (no name lookup; index < stations().size()).
  const StationModalShape& AtIndex(std::size_t index) const { return shapes_[index]; }

  /// Q = Phi_u^T force_B + Phi_theta^T moment_B (n).
  static Eigen::VectorXd GeneralizedForce(const StationModalShape& shape, const Eigen::Vector3d& force_B,
                                          const Eigen::Vector3d& moment_B);

  /// eta'' = Q - 2 zeta omega eta' - omega^2 eta (all n).
  Eigen::VectorXd Acceleration(const Eigen::VectorXd& eta, const Eigen::VectorXd& eta_dot,
                               const Eigen::VectorXd& generalized_force) const;

  /// omega (rad/s) and zeta of every mode (n).
  const Eigen::VectorXd& omega_rad_s() const { return omega_; }
  const Eigen::VectorXd& damping_ratio() const { return zeta_; }

 private:
  ModalCondition condition_;
  void Fill();  // omega_, zeta_ and shapes_ from condition_ and stations_

  std::vector<std::string> stations_;
  std::vector<StationModalShape> shapes_;  // per station
  Eigen::VectorXd omega_, zeta_;
};

}  // namespace lvlin
