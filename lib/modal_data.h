#pragma once
// Bending-mode data of a flexible launch vehicle at a set of flight conditions.
//
// A flight condition (a flight time, e.g. lift-off, max q, burn-out) holds the
// lateral bending modes of the vehicle frozen at that time. Every mode is
// given at the same named stations the plant uses (pivot, piston anchors,
// IMU and gyros, each aerodynamic slice), so the plant looks values up by
// station name and never by a structural grid number.
//
// Frames and signs (body frame B, docs/design.md: x_B along the axis towards the
// nose, stations in metres along +x_B):
//   pitch-plane bending: the elastic axis deflects along z_B (x_B-z_B plane);
//                        the cross-section rotates about y_B;
//   yaw-plane bending:   the elastic axis deflects along y_B (x_B-y_B plane);
//                        the cross-section rotates about z_B.
// With modal coordinate eta_i of mode i, at station s
//   lateral elastic displacement   w(s)      = displacement_i(s) * eta_i   (along z_B or y_B)
//   elastic slope                  dw/dx_B(s) = slope_i(s) * eta_i
// and, by the right-hand rule, the small rotation of the cross-section is
//   pitch plane: theta_y = -dw_z/dx_B        yaw plane: theta_z = +dw_y/dx_B.
// G7 tabulates sigma = minus the slope with x measured aft, i.e. sigma =
// dw/dx_B when its displacement is taken along +z_B (docs/references.md section 2).
//
// Mass normalisation: every shape held here satisfies phi^T M phi = 1 (unit
// generalised mass), so eta has units sqrt(kg)*m, displacement 1/sqrt(kg),
// slope 1/(sqrt(kg)*m) and bending moment N*m per unit eta. Input with a
// generalised mass M_i != 1 (e.g. shapes normalised to 1 at the pivot, as in
// G7) is scaled by 1/sqrt(M_i) on reading (NormalizeToUnitModalMass); the
// given M_i is kept in `input_generalized_mass_kg` for reports.
//
// Units: SI inside (omega in rad/s). Frequencies in Hz appear only in the
// CSV form (`freq_hz`), which also accepts `omega_rad_s`.
//
// ## CSV form (one file per flight condition)
// A table with one column per mode and one row per field. Lines starting
// with '#' and blank lines are ignored; cells are separated by commas and
// trimmed of blanks. The first row names the modes:
//
//     # G7 Appendix A, t = 72 s, pitch plane
//     field,               pitch1,  pitch2,  pitch3
//     plane,               pitch,   pitch,   pitch
//     freq_hz,             3.008,   9.661,   13.862      (or omega_rad_s)
//     damping_ratio,       0.005,   0.005,   0.005
//     generalized_mass_kg, 23204,   139372,  26853       (optional, default 1)
//     displacement.pivot,  1,       1,       1
//     slope.pivot,         -0.2126, -0.56102, 1.85367    (G7 sigma: x aft, -slope)
//     displacement.imu,    ...
//     slope.imu,           ...
//     bending_moment.sta12, ...                           (one row per load station)
//
// Rows `displacement.<station>` and `slope.<station>` are required for every
// station of the case and only for those; `bending_moment.<load station>` for
// every load station when the case names load stations, and then only those.
// Mode names must be unique; `plane` is `pitch` or `yaw`.
//
// Errors (all InputError, "file:line: field: message"): a row with a number
// of values different from the number of modes in the header (wrong mode
// count), a non-numeric value, a shape row for an unknown station, a missing
// or duplicated station row, a non-positive frequency or generalised mass, a
// negative damping ratio, an unknown plane.

#include <Eigen/Dense>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lvlin {

enum class BendingPlane { kPitch, kYaw };

/// "pitch" or "yaw".
std::string_view BendingPlaneName(BendingPlane plane);

/// One lateral bending mode at one flight condition, mass-normalised.
struct BendingMode {
  std::string name;                        ///< unique in its condition, e.g. "pitch1"
  BendingPlane plane = BendingPlane::kPitch;
  double omega_rad_s = 0;                  ///< undamped natural frequency, > 0
  double damping_ratio = 0;                ///< structural damping ratio zeta, >= 0
  double input_generalized_mass_kg = 1;    ///< M_i as given; shapes below are already / sqrt(M_i)
  Eigen::VectorXd displacement;            ///< [num stations] per unit eta, 1/sqrt(kg)
  Eigen::VectorXd slope;                   ///< [num stations] dw/dx_B per unit eta, 1/(sqrt(kg) m)
  Eigen::VectorXd bending_moment;          ///< [num load stations] N*m per unit eta; empty if none
};

/// The modes of the vehicle frozen at one flight time.
struct ModalCondition {
  double flight_time_s = 0;
  std::vector<BendingMode> modes;
  std::string source;  ///< file the modes came from (for messages)

  /// Number of modes in a plane.
  int NumModes(BendingPlane plane) const;
};

/// Modal data of a vehicle: stations and the conditions in flight-time order.
struct ModalData {
  std::vector<std::string> stations;       ///< names; index into displacement/slope
  std::vector<std::string> load_stations;  ///< names; index into bending_moment
  std::vector<ModalCondition> conditions;  ///< strictly increasing flight_time_s

  /// Index of a station, or -1.
  int StationIndex(std::string_view name) const;
  /// Index of a load station, or -1.
  int LoadStationIndex(std::string_view name) const;
};

/// Scales displacement, slope and bending moment by 1/sqrt(M_i) so the mode
/// has unit generalised mass; M_i is `input_generalized_mass_kg` (> 0).
void NormalizeToUnitModalMass(BendingMode& mode);

/// Reads one flight condition in the CSV form above. `stations` and
/// `load_stations` are the case's lists; shapes are returned mass-normalised
/// in the order of `stations`. Throws InputError (file, line, field).
ModalCondition ReadModalCsv(const std::filesystem::path& file, double flight_time_s,
                            const std::vector<std::string>& stations,
                            const std::vector<std::string>& load_stations);

/// Checks a whole data set: at least one condition, flight times strictly
/// increasing, every condition with the same number of modes per plane, shape
/// sizes matching the station lists, positive frequencies, non-negative
/// damping, unique mode names per condition. `source` names the case file.
/// Throws InputError.
void ValidateModalData(const ModalData& data, const std::string& source);

}  // namespace lvlin
