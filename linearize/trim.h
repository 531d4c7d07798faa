#pragma once
// Trim: find an operating point at a flight time where chosen components of
// the tangent-space derivative vanish, by Levenberg-Marquardt on chosen free
// variables.
//
// Free variables z (scaled):
//   - tangent coordinates of the state, by tangent_specs() name (e.g. the
//     nozzle angles, piston motor positions, controller states, body rates):
//     x = Retract(x_k, dz_s .* scale_s), so an attitude is moved on the
//     manifold;
//   - injected signal offsets, by signal (or group) name: the offset is
//     added to the signal's used value through SignalInjection::delta (e.g.
//     a command bias), scaled by the signal's scale (numerical_jacobian.h).
// Residuals r (scaled, [1/s]): chosen components i of the tangent rate
//     r_i = f_i / tangent_scale_i,   f = d(dx)/dt = M(x) xdot  (numerical_jacobian.h).
//
// Method: Levenberg-Marquardt with Marquardt's diagonal scaling (D. W.
// Marquardt, SIAM J. Appl. Math. 11(2), 1963), Jacobian J of r with respect
// to z by central differences at each accepted iterate; the step solves
//     (J'J + lambda diag(J'J)) dz = -J' r
// by a rank-revealing QR on unit-norm columns; lambda shrinks by 10 after a step that lowers |r|
// and grows by 10 otherwise (lambda -> 0 is Newton's method, so a square,
// regular problem converges quadratically). Iterates while a step lowers
// the residuals and some |r_i| is above the tolerance; converged when every
// |r_i| is then below the tolerance or below its round-off floor, whichever
// is larger (TrimOptions::roundoff_factor): one criterion, relative to the
// precision the plant's evaluation can reach.
//
// A frozen-time launcher point is not an equilibrium: the translational
// acceleration cannot be trimmed away. Every tangent component is reported
// (name, value, scaled value, whether trimmed) so the untrimmed ones are
// seen, and Linearize drops them as the affine offset f0 (linearize.h).
//
// Throws InputError (at `problem.where`, key "<where.key>") when a name is
// unknown (closest names listed) or listed twice: what the user wrote. A
// trim that does not converge is an outcome, not an error: the result's
// status says why it stopped, its point is the last iterate and its
// diagnosis lists the residuals that remain above their acceptance with
// values and units. The case pipeline (app/run_case.h) reports that
// diagnosis at the case's [trim] and the `lvlin` command exits with status 2,
// writing nothing.
//
// The steps (linearize/trim.cpp): resolve the problem's names; evaluate the
// model at the start (the openings frozen there); Levenberg-Marquardt
// iterations; acceptance at the round-off floor; the report.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "lib/errors.h"
#include "lib/system.h"
#include "linearize/numerical_jacobian.h"
#include "linearize/operating_point.h"

namespace lvlin {

struct TrimProblem {
  std::vector<std::string> free_states;   ///< tangent coordinate names
  std::vector<std::string> free_signals;  ///< signal or group names (offsets)
  std::vector<std::string> residuals;     ///< tangent coordinate names
  /// Signals opened during the trim (frozen at their value at the start).
  std::vector<std::string> openings;
  InputLocation where;  ///< for error messages, e.g. {case file, line, "trim"}
};

struct TrimOptions {
  /// Largest scaled residual accepted [1/s]: 1e-9 is far below any physical
  /// rate of interest (a 1e-2 rad attitude scale drifting at 1e-11 rad/s).
  double tolerance = 1e-9;
  /// A residual is also accepted at its round-off floor, when that is above
  /// `tolerance`: roundoff_factor times the larger of eps * sum_c
  /// |dr_i/dz_c| |z_c| (z the scaled free variables, |z_c| >= 1: what
  /// rounding the free variables to double precision changes) and the
  /// evaluation noise of r_i measured at the iterate (r at a few-ulp move of
  /// the free variables, less the Jacobian's prediction: the plant's sums of
  /// large, nearly cancelling thrust, gravity and flexseal moments). 10 keeps
  /// the acceptance an order above the floor LM can reach; 0 leaves the
  /// tolerance alone.
  double roundoff_factor = 10.0;
  /// Accepted LM iterations; Newton needs ~5 from a reasonable guess.
  int max_iterations = 50;
  /// Initial Marquardt parameter: small, so the first step is nearly Newton.
  double initial_lambda = 1e-6;
  /// Give up when lambda exceeds this (no descent direction left).
  double max_lambda = 1e12;
  NumericalJacobianOptions jacobian;

  /// Empty when every field is in its range, else what is wrong (one line
  /// per field), e.g. "tolerance must be positive, got 0".
  std::string Validate() const;
};

struct TrimResidual {
  std::string name;   ///< tangent coordinate whose rate this is
  std::string unit;   ///< unit of the rate: the coordinate's unit + "/s"
  double value = 0;   ///< f_i [unit]
  double scaled = 0;  ///< f_i / tangent_scale_i [1/s]
  bool trimmed = false;  ///< a chosen residual
};

struct TrimVariable {
  std::string name, unit;
  bool is_signal = false;
  /// State: the state component's value (vector coordinate) or the tangent
  /// offset from the initial state (manifold coordinate); signal: used value.
  double initial = 0, final = 0;
};

/// Why a trim stopped.
enum class TrimStatus {
  kConverged,       ///< every chosen residual below the tolerance or its round-off floor
  kIterationLimit,  ///< max_iterations steps taken, some residual still above
  kNoDescent,       ///< no step lowers the residuals (lambda beyond max_lambda), or nothing is free
};

struct TrimResult {
  TrimStatus status = TrimStatus::kConverged;
  bool converged() const { return status == TrimStatus::kConverged; }
  /// Empty when converged; else what stopped the trim and the chosen
  /// residuals above their acceptance, e.g. "trim did not converge (50
  /// iterations); residuals above 1e-09 1/s (scaled) and above their
  /// round-off floor: body.rate.q = 0.0012 rad/s/s (scaled 0.12)".
  std::string diagnosis;
  /// The trimmed (t, x, injection), or the last iterate when the trim did
  /// not converge; trim_residual_norm set either way.
  OperatingPoint point;
  std::vector<TrimResidual> residuals;  ///< every tangent component, in order
  std::vector<TrimVariable> variables;  ///< the free variables
  double trimmed_residual_norm = 0;     ///< |r| over the chosen residuals [1/s]
  double untrimmed_residual_norm = 0;   ///< |f/scale| over the others [1/s]
  int iterations = 0;
  long evaluations = 0;  ///< model evaluations
};

/// Trims `system` at flight time t starting from state x_init (and optional
/// injection). InputError for a name the problem gets wrong;
/// std::invalid_argument "Trim: ..." for options out of range; a trim that
/// does not converge returns with its status (header comment).
TrimResult Trim(const System& system, double t, const Eigen::VectorXd& x_init,
                const TrimProblem& problem, const TrimOptions& options = {},
                const SignalInjection& injection = {});

/// Index of a tangent coordinate by name; InputError at `where` with the
/// closest names otherwise.
int ResolveTangent(const System& system, const std::string& name, const InputLocation& where);

/// Every residual, one per line, for a report:
/// "  body.rate.q  -1.2e-12 rad/s/s  (scaled -1.2e-10 1/s)  trimmed".
std::string FormatResiduals(const std::vector<TrimResidual>& residuals);

}  // namespace lvlin
