#pragma once
// Import of real eigenvectors from a Nastran SOL 103 punch file (.pch).
//
// ## The punch format read here (fixed field, 80 columns)
// Every eigenvector is preceded by a header block of '$' lines; the data lines
// of a grid point come in pairs:
//
//   $TITLE   = LAUNCHER BEAM MODEL                                                 1
//   $SUBTITLE=                                                                     2
//   $LABEL   = FLIGHT TIME 72 S                                                    3
//   $EIGENVECTOR                                                                   4
//   $REAL OUTPUT                                                                   5
//   $SUBCASE ID =           1                                                      6
//   $EIGENVALUE =  1.4103000E+02  MODE =     7                                     7
//         1212       G      1.000000E+00      0.000000E+00      2.100000E-02       8
//   -CONT-                  0.000000E+00     -2.126000E-01      0.000000E+00       9
//
//   columns  1-10  grid id (integer)          -CONT- in columns 1-6 on the
//   columns 11-18  point type (G)              continuation line
//   columns 19-36, 37-54, 55-72: T1 T2 T3 on the grid line, R1 R2 R3 on the
//                  continuation line (real, E format; any C++ number form)
//   columns 73-80  sequence number (ignored)
// Translations T1..T3 and rotations R1..R3 are in the grid's output
// coordinate system. `$EIGENVALUE` is lambda = omega^2 (rad^2/s^2). Blocks of
// other output types ($DISPLACEMENTS, $ELEMENT FORCES, ...) are skipped;
// complex eigenvectors (REAL-IMAGINARY or MAGNITUDE-PHASE output) are refused.
// Scalar points (type S, one value, no continuation) are read as T1.
//
// ## Mapping to lvlin stations and body axes
// A PunchMapping says which grid is which station and which Nastran component
// (with a sign) is the body-frame displacement and slope of each bending
// plane (modal_data.h conventions). The defaults suit a model whose basic
// frame has X along the vehicle axis towards the nose and Y, Z along y_B, z_B:
//   pitch: displacement = +T3 (along z_B), slope dw_z/dx_B = -R2 (theta_y = -dw_z/dx)
//   yaw:   displacement = +T2 (along y_B), slope dw_y/dx_B = +R3 (theta_z = +dw_y/dx)
// A model with X measured aft flips both slopes (and one displacement axis).
// Nastran writes mass-normalised eigenvectors with NORM=MASS (generalised
// mass 1, the default here); for other normalisations give each mode's
// generalised mass and the shapes are scaled to unit modal mass on import.
// A mode whose plane is not given goes to the plane with the larger sum of
// squared mapped displacements. Modes are assumed planar: the other plane's
// components are not used.
//
// Errors (InputError, "file:line: field: message"): missing grid in an
// eigenvector, wrong mode count or a selected MODE absent, non-numeric field,
// non-positive eigenvalue of a selected mode, a grid line without its
// -CONT- line, repeated grid or MODE, malformed $EIGENVALUE line, a line
// ending inside a number field (a truncated record: numbers are
// right-justified, so the field lost digits).

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lib/modal_data.h"

namespace lvlin {

/// The six components of one grid in one eigenvector, as punched.
struct PunchGridRecord {
  std::array<double, 6> values{};  ///< T1 T2 T3 R1 R2 R3
  int line = 0;                    ///< line of the grid (first) line
};

/// One real eigenvector of the punch file.
struct PunchEigenvector {
  int mode = 0;             ///< Nastran MODE number
  double eigenvalue = 0;    ///< lambda = omega^2, rad^2/s^2
  int header_line = 0;      ///< line of the $EIGENVALUE header
  std::map<int, PunchGridRecord> grids;  ///< by grid id
};

/// What a punch file holds (eigenvectors in file order).
struct PunchFile {
  std::string file;
  std::string title, subtitle, label;  ///< of the first eigenvector
  std::vector<PunchEigenvector> eigenvectors;
};

/// Reads every real eigenvector of a punch file. Throws InputError.
PunchFile ReadPunchEigenvectors(const std::filesystem::path& file);

/// A Nastran displacement component: 0..5 = T1 T2 T3 R1 R2 R3.
struct SignedComponent {
  int component = 0;
  double sign = 1.0;
};

/// Parses "T3", "+T3", "-R2" (case-insensitive). Returns nullopt otherwise.
std::optional<SignedComponent> ParseSignedComponent(std::string_view text);

/// Components giving body displacement and slope in one bending plane.
struct PunchPlaneAxes {
  SignedComponent displacement;
  SignedComponent slope;
};

/// A Nastran mode chosen for the model.
struct PunchModeSelection {
  int mode = 0;                         ///< Nastran MODE number
  std::string name;                     ///< lvlin name; empty: "<plane><k>" in selection order
  std::optional<BendingPlane> plane;    ///< empty: classified from the mapped displacements
  std::optional<double> damping_ratio;  ///< empty: PunchMapping::damping_ratio
  double generalized_mass_kg = 1.0;     ///< of the punched eigenvector (1 with NORM=MASS)
};

struct PunchMapping {
  /// station name -> grid id, for every station of the case.
  std::vector<std::pair<std::string, int>> station_grids;
  PunchPlaneAxes pitch{{2, +1.0}, {4, -1.0}};  ///< +T3, -R2
  PunchPlaneAxes yaw{{1, +1.0}, {5, +1.0}};    ///< +T2, +R3
  /// Modes to use, in this order. Empty: every eigenvector in the file (then
  /// all must be elastic: leave rigid-body modes out by selecting).
  std::vector<PunchModeSelection> modes;
  double damping_ratio = 0.0;           ///< default structural damping ratio, >= 0
  std::optional<int> expected_mode_count;  ///< eigenvectors the file must hold
};

/// Builds one flight condition from a parsed punch file: shapes at `stations`
/// (every station must have a grid in `mapping`), mass-normalised.
/// Throws InputError.
ModalCondition ModalConditionFromPunch(const PunchFile& punch, double flight_time_s,
                                       const std::vector<std::string>& stations,
                                       const PunchMapping& mapping);

/// ReadPunchEigenvectors then ModalConditionFromPunch.
ModalCondition ReadModalPunch(const std::filesystem::path& file, double flight_time_s,
                              const std::vector<std::string>& stations,
                              const PunchMapping& mapping);

}  // namespace lvlin
