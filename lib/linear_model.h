#pragma once
// LinearModel: a continuous-time linear time-invariant state-space model
//
//     dx/dt = A x + B u
//         y = C x + D u
//
// with named, unit-carrying states, inputs and outputs and a record of where
// it came from. It is what linearize/ produces from the nonlinear plant, what
// lib/ exports and imports, and what analysis/ consumes.
//
// Conventions (as in every linearisation about an operating point): x, u and
// y are deviations from the trim point, x - x0, u - u0 and y - y0. Units are
// SI ("rad", "m", "N", "rad/s", "N*m", "1" for dimensionless).
//
// | matrix | rows x cols |
// |--------|-------------|
// | A      | n x n       |
// | B      | n x m       |
// | C      | p x n       |
// | D      | p x m       |

#include <Eigen/Dense>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace lvlin {

/// Where a LinearModel came from. Fields not known stay empty / NaN.
struct Provenance {
  std::string source;  ///< case file or imported model file
  double flight_time_s = std::numeric_limits<double>::quiet_NaN();  ///< trim flight time
  /// Norm of the scaled state-derivative residual at the trim point; a frozen-
  /// time launcher point is not an exact equilibrium, so this is reported.
  double trim_residual_norm = std::numeric_limits<double>::quiet_NaN();
  std::string lvlin_version = LVLIN_VERSION;  ///< version that wrote the model
  std::string notes;  ///< free text: openings, request, method
};

/// The point a linearised model was taken about, so the deviations x, u, y
/// of the model can be turned back into absolute values:
///
/// | field    | size                | unit                    | meaning |
/// |----------|---------------------|-------------------------|---------|
/// | t_s      | 1                   | s                       | flight time (NaN unknown) |
/// | x0       | nonlinear states N  | x0_units                | the nonlinear state (N may differ from n: an attitude quaternion has 4 entries, its tangent 3) |
/// | x0_names, x0_units | N         |                         | names and SI units of the entries of x0 |
/// | u0       | m (model inputs)    | input_units             | used value of each input at the point |
/// | y0       | p (model outputs)   | output_units            | computed value of each output |
/// | residual | n (model states)    | state_units per second  | d(dx)/dt at x0: the affine term a frozen-time point keeps (trimmed components ~0, the translational acceleration not) |
///
/// Models from other tools have none (LinearModel::operating_point empty).
struct ModelOperatingPoint {
  double t_s = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd x0;
  std::vector<std::string> x0_names, x0_units;
  Eigen::VectorXd u0, y0, residual;
};

struct LinearModel {
  Eigen::MatrixXd A, B, C, D;
  std::vector<std::string> state_names, input_names, output_names;
  std::vector<std::string> state_units, input_units, output_units;
  Provenance provenance;
  /// Where the model was linearised; empty for imported models without one.
  std::optional<ModelOperatingPoint> operating_point;

  int num_states() const { return static_cast<int>(A.rows()); }
  int num_inputs() const { return static_cast<int>(B.cols()); }
  int num_outputs() const { return static_cast<int>(C.rows()); }

  /// Input j's name (0-based), "u<j+1>" where it has none.
  std::string InputName(int j) const { return NameOr(input_names, j, "u"); }
  /// Output i's name (0-based), "y<i+1>" where it has none.
  std::string OutputName(int i) const { return NameOr(output_names, i, "y"); }

 private:
  static std::string NameOr(const std::vector<std::string>& names, int k, const char* prefix) {
    if (k >= 0 && k < static_cast<int>(names.size()) && !names[static_cast<size_t>(k)].empty())
      return names[static_cast<size_t>(k)];
    return prefix + std::to_string(k + 1);
  }
};

}  // namespace lvlin
