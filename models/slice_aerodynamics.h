#pragma once
// Slice (strip) aerodynamics of a slender, axisymmetric launcher: N slices
// along the body axis, each with its own normal-force, axial-force and
// pitching-moment coefficient tables in total angle of attack and Mach, fed
// by the LOCAL air-relative velocity at the slice.
//
// ## Frames and kinematics
// Body frame B (docs/design.md): x_B along the axis to the nose, origin O at
// station 0; frame I launch-site inertial (x up, y east, z north). Slice i
// sits at the body point
//     p_i = (station_i, 0, 0) + u_el_i                               (B, m)
// and its local frame S_i is B turned by the elastic rotation theta_el_i
// (R_BS = exp([theta_el_i]x), the cross-section's small rotation of
// models/bending_modes.h, so the local axis is the deflected elastic axis).
// Its air-relative velocity, in S_i axes, is
//     v_i = R_BS^T ( R_IB^T (v_O - w(h_i)) + omega x p_i + u_el_dot_i )
// with v_O the inertial velocity of O, omega the body rate (B), u_el_dot the
// elastic velocity (B, relative to the body frame) and w(h_i) the wind (I) at
// the slice's geometric altitude h_i = |r_O + R_IB p_i| - R_E (r_O from
// Earth's centre): a gust front sweeps along the vehicle, slice by slice.
// Density and speed of sound are the FREE STREAM's, taken at the reference
// point the caller gives (the plant: the composite CG), so that the slices
// of a rigid vehicle add up exactly to a whole-vehicle model; pressure
// variations along the body belong in the coefficients.
//
// ## Angles
// With (u, v, w) = v_i and V = |v_i|:
//     alpha_local = atan2(w, u_r),  beta_local = atan2(v, u_r),
//     u_r = hypot(u, 0.1 m/s)  (as the plant's aero.alpha / aero.beta: smooth
//                               at zero airspeed),
//     alpha_total = atan2(hypot(v, w), u)  in [0, pi]   (table abscissa).
// An axisymmetric slice's coefficients depend on the total angle of attack
// only; the normal force lies in the plane of incidence.
//
// ## Loads (S_i axes, then turned to B by R_BS)
//     q = 1/2 rho V^2,  S = reference area, L = reference length
//     normal force  (F_y, F_z) = -q S CN(M, alpha_t) (v, w) / hypot(v, w)
//                              = -1/2 rho S V G_N (v, w),  G_N = CN / sin(alpha_t)
//     axial force   F_x        = -q S CA(M, alpha_t)
//     moment        M          = q S L CM(M, alpha_t) e_m,  e_m = e_perp x x_S
//                              = 1/2 rho S L V G_M (0, w, -v), G_M = CM / sin(alpha_t)
// about the slice point, M = V / a. CM > 0 is nose-up (raises the local
// angle of attack: a positive moment about y_S for w > 0). G = C / sin is
// replaced by its limit C' / cos when sin(alpha_t) < 1e-6, so the loads are
// smooth through zero incidence and O(V^2) at zero airspeed. The tables must
// therefore vanish at alpha_t = 0 (CN, CM; checked). With CN = CN_alpha(M)
// sin(alpha_t) and CA = CA(M) cos(alpha_t) a slice is exactly the plant's
// whole-vehicle law (vehicle_params.h, AeroParams).
//
// ## Sums
//     force_B  = sum_i F_i
//     moment_B = sum_i (p_i - c) x F_i + M_i       about a point c (B, m)
//     Q_k      = sum_i Phi_u,k(s_i)^T F_i + Phi_theta,k(s_i)^T M_i
// the generalised force on mode k (models/bending_modes.h: virtual work of
// the slice loads through the modal displacement and rotation at the slice).
//
// ## Tables
// Table2D with x = Mach (1) and y = alpha_total (rad), both clamped outside
// their grids. The alpha grid must start at 0 and stay within [0, pi].
//
// Throws: the constructor throws InputError (key relative to the case, e.g.
// "aero.slice[3].reference_area_m2", file = `source`) for unsorted stations,
// non-positive area or length, a missing table, an alpha grid not starting
// at 0, CN or CM not zero at alpha 0. Evaluate() throws std::invalid_argument
// when `elastic` is neither empty nor one entry per slice.

#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "models/bending_modes.h"
#include "models/vehicle_params.h"

namespace lvlin {

/// Regularisation of the axial airspeed (m/s) in the incidence angles, the
/// plant's aero.alpha / aero.beta and each slice's alpha_local / beta_local:
/// atan2(w, hypot(u, kAirspeedFloor)).
inline constexpr double kAirspeedFloor = 0.1;

/// Rigid motion of the vehicle and the free stream, for all slices.
struct SliceFlowInput {
  Eigen::Matrix3d R_IB = Eigen::Matrix3d::Identity();     ///< attitude, B to I
  Eigen::Vector3d velocity_I = Eigen::Vector3d::Zero();   ///< inertial velocity of O (station 0), I axes (m/s)
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();      ///< body rate (p, q, r) in B (rad/s)
  /// Position of O from Earth's centre, I axes (m); with earth_radius it
  /// gives each slice's geometric altitude for the wind.
  Eigen::Vector3d origin_from_earth_centre_I = Eigen::Vector3d(6378137.0, 0, 0);
  double earth_radius = 6378137.0;  ///< R_E (m): altitude h = |r| - R_E
  double density_kg_m3 = 0;         ///< free-stream density
  double speed_of_sound_m_s = 340;  ///< free-stream speed of sound (> 0)
  /// Air velocity (I axes, m/s) at a geometric altitude (m); empty: calm.
  std::function<Eigen::Vector3d(double)> wind_I;
  /// false: alpha_local and beta_local are left 0 (an evaluation for the
  /// state derivative alone; the loads do not use them).
  bool local_angles = true;
};

/// Elastic motion at one slice, B axes (all zero: rigid). The plant with
/// bending modes fills it from Phi_u eta, Phi_theta eta, Phi_u eta_dot.
struct SliceElasticState {
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  ///< u_el (m)
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();      ///< theta_el, small rotation (rad)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< du_el/dt relative to B (m/s)
};

/// Flow and loads of one slice.
struct SliceLoad {
  Eigen::Vector3d point_B = Eigen::Vector3d::Zero();         ///< p_i, application point (m)
  Eigen::Vector3d air_velocity_S = Eigen::Vector3d::Zero();  ///< v_i in the slice frame (m/s)
  double altitude = 0;          ///< geometric altitude of the slice (m)
  double alpha_local = 0;       ///< rad
  double beta_local = 0;        ///< rad
  double alpha_total = 0;       ///< rad, in [0, pi]
  double mach = 0;              ///< 1
  double dynamic_pressure = 0;  ///< Pa
  Eigen::Vector3d force_B = Eigen::Vector3d::Zero();   ///< N, at point_B
  Eigen::Vector3d moment_B = Eigen::Vector3d::Zero();  ///< N m, the CM couple
};

/// All slices and their sums.
struct SliceAeroLoads {
  std::vector<SliceLoad> slices;
  Eigen::Vector3d reference_point_B = Eigen::Vector3d::Zero();  ///< c (m)
  Eigen::Vector3d force_B = Eigen::Vector3d::Zero();            ///< sum of forces (N)
  Eigen::Vector3d moment_B = Eigen::Vector3d::Zero();           ///< about c (N m)
};

class SliceAerodynamics {
 public:
  /// No slices (the whole-vehicle model applies).
  SliceAerodynamics() = default;
  /// Checks the slices (see the header comment); empty names become
  /// SliceName(i, n). `source` is the case file for messages.
  explicit SliceAerodynamics(std::vector<AeroSliceParams> slices, const std::string& source = {});

  int size() const { return static_cast<int>(slices_.size()); }
  bool empty() const { return slices_.empty(); }
  const std::vector<AeroSliceParams>& slices() const { return slices_; }

  /// Loads of every slice and their sums about `reference_point_B`.
  /// `elastic`: empty (rigid) or one entry per slice.
  SliceAeroLoads Evaluate(const SliceFlowInput& flow, const Eigen::Vector3d& reference_point_B,
                          const std::vector<SliceElasticState>& elastic = {}) const;
  /// The same into `out`, whose storage is reused (the plant's per-thread
  /// buffer: no allocation per evaluation).
  void Evaluate(const SliceFlowInput& flow, const Eigen::Vector3d& reference_point_B,
                const std::vector<SliceElasticState>& elastic, SliceAeroLoads* out) const;

  /// Elastic state at every slice from modal coordinates: the shapes of the
  /// stations named like the slices (slice01...). Throws InputError (from
  /// BendingModes::At) when the modal data lack a slice station.
  std::vector<SliceElasticState> ElasticStates(const BendingModes& modes, const Eigen::VectorXd& eta,
                                               const Eigen::VectorXd& eta_dot) const;
  /// The same into `out` (resized to one entry per slice, storage reused).
  void ElasticStates(const BendingModes& modes, const Eigen::VectorXd& eta, const Eigen::VectorXd& eta_dot,
                     std::vector<SliceElasticState>* out) const;
  /// Generalised forces Q (modes.num_modes()) of the slice loads.
  Eigen::VectorXd GeneralizedForce(const BendingModes& modes, const SliceAeroLoads& loads) const;

  /// The position of each slice's station in `modal_stations` (the modal
  /// data's station list, which every BendingModes of the plant shares), so
  /// the two calls above look shapes up by index instead of by name.
  void BindStations(const std::vector<std::string>& modal_stations);

 private:
  const StationModalShape& ShapeOf(const BendingModes& modes, std::size_t slice) const;

  std::vector<AeroSliceParams> slices_;
  /// Per slice: CN, CA and CM on one grid, so one lookup serves all three.
  std::vector<char> one_grid_;
  std::vector<int> station_of_slice_;   ///< -1: not in the list (At reports it)
  std::size_t bound_stations_ = 0;      ///< size of the bound list
};

/// Generalised forces of slice loads with explicit shapes, one per slice:
/// Q = sum_i shapes[i].displacement^T F_i + shapes[i].rotation^T M_i.
Eigen::VectorXd SliceGeneralizedForce(const SliceAeroLoads& loads,
                                      const std::vector<const StationModalShape*>& shapes);

/// "slice07": index i (0-based) of n slices, 1-based, zero-padded to two
/// digits (three when n > 99).
std::string SliceName(int i, int n);

}  // namespace lvlin
