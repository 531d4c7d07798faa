#pragma once
// Sparse Jacobians by column colouring (Curtis, Powell & Reid, "On the
// estimation of sparse Jacobian matrices", J. Inst. Maths Applics 13, 1974).
//
// The central differences of linearize/numerical_jacobian.h perturb one
// column at a time: 2 (n + m) model evaluations for n tangent states and m
// inputs. Two columns that share no nonzero row ("structurally orthogonal")
// can be perturbed together: every row then sees only one of them, so one
// pair of evaluations gives both columns exactly as the one-at-a-time
// differences would (bit for bit, when the pattern is right). Greedy
// colouring of the column intersection graph (largest columns first) groups
// the columns; a flexible launcher with N bending modes has O(1) colours
// instead of O(N) columns, because each mode's rows couple only to itself and
// the rigid-body/actuator states.
//
// The pattern is that of the AMBIENT derivative the model evaluates,
//
//   rows  0 .. num_states-1            xdot (nonlinear coordinates)
//         num_states .. +num_outputs    y (output signals)
//   cols  0 .. num_tangent-1           tangent state dx
//         num_tangent .. +num_inputs    input perturbation du
//
// and the tangent A is M(x0) dxdot/d(dx) + chart term, exactly as in the
// dense method. Manifold (e.g. attitude quaternion) tangent coordinates each
// get a colour of their own: a retraction of two of them at once is a single
// combined rotation, not two separable perturbations.
//
// Pattern detection (when the caller has no structural pattern): a probing
// pass perturbing each column one-sidedly by `probe_relative_step` times its
// scale, at x0 and at `random_points` random points within `random_radius`
// scales of x0: (n + m + 1) evaluations per point; an entry is structural if
// the evaluated value changes at all. The union of both: the random point
// finds entries that happen to vanish at the trim point (a term multiplied by
// a zero body rate or wind), x0 those that vanish away from it (a clamped
// table or a limit reached at the random point; the launcher plant at the
// pad has two). The pattern depends on the model
// structure only, so detect it once and reuse it for every flight time and
// every linearisation of the same plant and request (`lvlin run` over a list
// of times); the coloured differences then cost 2 colours + 2 evaluations.
//
// Safety check: after the coloured differences, one extra central
// difference along a random combination of ALL columns is compared with the
// Jacobian's prediction J d, row by row, to 1e-6 of the row's terms |J| |d|
// (plus rounding of f and a floor of 1e-9 of a step on the row's scale). A
// nonzero the pattern missed shows
// up there; the method then falls back to the dense differences (and says so
// in the result), so a wrong pattern costs time, never accuracy.

#include <string>
#include <vector>

#include "linearize/numerical_jacobian.h"

namespace lvlin {

/// Nonzero rows of each column of the ambient Jacobian (layout above).
struct JacobianPattern {
  int rows = 0, cols = 0;
  std::vector<std::vector<int>> column_rows;  ///< per column, ascending rows
  long nonzeros() const;
  /// 0/1 dense picture, rows x cols, for tests and printing.
  Eigen::MatrixXi Dense() const;
};

struct ColumnColouring {
  std::vector<int> colour_of_column;             ///< size cols
  std::vector<std::vector<int>> columns_of_colour;
  int num_colours() const { return static_cast<int>(columns_of_colour.size()); }
};

/// Greedy Curtis-Powell-Reid colouring of the column intersection graph:
/// columns in decreasing order of their nonzero count, each given the lowest
/// colour not used by a column sharing a row with it. `singleton_columns`
/// get colours of their own. Throws std::invalid_argument for a column
/// index out of range.
ColumnColouring CurtisPowellReidColouring(const JacobianPattern& pattern,
                                          const std::vector<int>& singleton_columns = {});

struct PatternProbeOptions {
  bool include_point = true;          ///< probe at x0
  int random_points = 1;
  double random_radius = 0.5;         ///< in tangent (and signal) scales
  double probe_relative_step = 1e-4;  ///< one-sided step, relative to the scale
  unsigned seed = 20240611;
  /// "" or the first bad field (lib/option_check.h): random_points >= 0,
  /// at least one probe point (include_point or random_points >= 1),
  /// random_radius positive, probe_relative_step in (0, 1].
  std::string Validate() const;
};

/// Probing pass (see above). `evaluations`, if given, receives the model
/// evaluations it used. The columns of each probe point run on `threads`
/// threads (linearize/numerical_jacobian.h, "Threads"; the pattern does not
/// depend on it). Throws std::invalid_argument "ProbeJacobianPattern:
/// <Validate()>" for bad options or threads < 0.
JacobianPattern ProbeJacobianPattern(const TangentSpaceModel& model,
                                     const PatternProbeOptions& options = {},
                                     long* evaluations = nullptr, int threads = 1);

struct SparseJacobianResult {
  TangentJacobians jacobians;  ///< same layout as CentralDifferenceJacobians
  int num_colours = 0;
  long evaluations = 0;          ///< coloured differences + safety check (+ dense fallback)
  long dense_evaluations = 0;    ///< what the dense method needs: 2 (n + m)
  bool safety_check_passed = false;
  double safety_check_ratio = 0.0;  ///< worst |measured - predicted| / tolerance
  bool fell_back_to_dense = false;
  std::string note;  ///< one line for provenance
};

/// Coloured central differences with the model's own per-variable steps.
/// The evaluations (two per colour and the safety check's two; the dense
/// fallback's columns) run on `threads` threads (linearize/numerical_jacobian.h,
/// "Threads"): the result is bit-identical whatever the count. Throws
/// std::invalid_argument if the pattern's size does not match the model
/// (num_states + num_outputs rows, num_tangent + num_inputs columns) or
/// threads < 0.
SparseJacobianResult ColouredCentralDifferenceJacobians(const TangentSpaceModel& model,
                                                        const JacobianPattern& pattern, int threads = 1);
/// With a colouring computed by the caller (must be valid for the pattern:
/// no two columns of a colour share a row; manifold columns alone).
SparseJacobianResult ColouredCentralDifferenceJacobians(const TangentSpaceModel& model,
                                                        const JacobianPattern& pattern,
                                                        const ColumnColouring& colouring, int threads = 1);

/// The manifold tangent columns of a model (its singletons for colouring).
std::vector<int> ManifoldColumns(const TangentSpaceModel& model);

}  // namespace lvlin
