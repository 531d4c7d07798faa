#pragma once
// Linearize: a System at an operating point -> LinearModel with named inputs,
// outputs and loop openings (the Simulink Control Design convention, see
// lib/signals.h and docs/design.md).
//
// A LinearizationRequest names
//   inputs    signals (or groups) where a perturbation u is added to the
//             used value;
//   outputs   signals (or groups) whose *computed* value is measured, y;
//   openings  signals (or groups) whose used value is frozen at its value at
//             the operating point: the feedback through them is cut. An input
//             at an opened signal injects the perturbation there, and the
//             same signal as an output measures what the loop returns, so
//             L(s) = -G_{y,u}(s) is the loop transfer under the plant's own
//             (positive, u = y) closure; under unity negative feedback pass
//             sign = -1 to ComputeLoopMargins.
//
// The result (lib/linear_model.h) is, in tangent coordinates dx about x0,
//     d(dx)/dt = A dx + B u          (A: n x n, B: n x m)
//            y = C dx + D u          (C: p x n, D: p x m)
// with n = System::num_tangent(), m and p the number of scalar input and
// output signals after group expansion. Names and units come from the
// System's tangent_specs() and signal registry.
//
// ## Not an equilibrium
// A launcher at a frozen flight time accelerates: f0 = d(dx)/dt at x0 is not
// zero (at least in the translational velocity). Linearize keeps the first-
// order Taylor model and drops f0, as every frozen-time analysis does;
// FirstOrderTaylorApproximation returns f0 and y0 too (Drake's name and
// idea), so callers can report it. Provenance.trim_residual_norm is the
// operating point's trimmed residual norm (linearize/trim.h), NaN if not
// trimmed.
//
// Throws InputError for an unknown signal name (listing the closest known
// names) and for a signal listed twice among the inputs (its columns would
// be identical). Empty lists are allowed (e.g. no inputs: eigenvalues only).

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "lib/errors.h"
#include "lib/linear_model.h"
#include "lib/system.h"
#include "linearize/numerical_jacobian.h"
#include "linearize/operating_point.h"
#include "linearize/sparse_jacobian.h"

namespace lvlin {

struct LinearizationRequest {
  std::vector<std::string> inputs, outputs, openings;
  /// Where the request came from (e.g. the case file and "analysis"), used
  /// to locate errors: "file:line: analysis.inputs: unknown signal ...".
  InputLocation where;
  /// One line, e.g. "inputs=[piston1.cmd]; outputs=[nozzle.yaw]; openings=[gnc.piston_cmd]".
  std::string ToString() const;
};

/// How the Jacobians are differenced (linearize/sparse_jacobian.h).
enum class JacobianMethod {
  kDense,     ///< one column at a time: 2 (n + m) + 1 model evaluations
  kColoured,  ///< Curtis-Powell-Reid colouring: 2 colours + 3 (+ a probe if no pattern)
};

struct LinearizeOptions {
  NumericalJacobianOptions jacobian;
  JacobianMethod jacobian_method = JacobianMethod::kDense;
  /// kColoured: the sparsity pattern to use, e.g. TaylorApproximation::
  /// jacobian_pattern of an earlier linearisation of the same plant and
  /// request (other flight times). Null: probed (ProbeJacobianPattern).
  std::shared_ptr<const JacobianPattern> jacobian_pattern;
  PatternProbeOptions pattern_probe;
  std::string source;  ///< case or model file, copied to Provenance::source
  /// Threads for the Jacobian's columns (kDense), colour groups and pattern
  /// probe (kColoured) (lib/parallel_for.h): 0 every core, 1 serial. The
  /// model and the evaluation count are bit-identical whatever the count
  /// (linearize/numerical_jacobian.h, "Threads": the System's const members
  /// are then called from several threads at once). A caller that already
  /// runs on every core (a campaign's cases) passes 1; RunCaseOptions::threads
  /// sets it for a case.
  int threads = 0;
  /// "" or the first bad field: threads >= 0, then jacobian and
  /// pattern_probe, named under their prefix ("jacobian.relative_step must
  /// be ...").
  std::string Validate() const;
};

struct TaylorApproximation {
  LinearModel model;
  Eigen::VectorXd f0;  ///< d(dx)/dt at the point (size n), the dropped affine term
  Eigen::VectorXd f0_scaled;  ///< f0 ./ tangent_scale [1/s]
  Eigen::VectorXd u0;  ///< used values of the inputs at the point (size m)
  Eigen::VectorXd y0;  ///< computed outputs at the point (size p)
  long evaluations = 0;  ///< model evaluations used
  /// kColoured: the pattern used (reuse it through LinearizeOptions) and the
  /// number of colours; null and 0 for kDense.
  std::shared_ptr<const JacobianPattern> jacobian_pattern;
  int jacobian_colours = 0;
};

/// The scalar signal ids a request list stands for (groups expanded, order
/// kept). Throws InputError at `where` with key `<where.key>.<list>` for an
/// unknown name, a repeat (unless allowed), or a readout (SignalUse::kReadout)
/// in the lists that receive an injection: "inputs", "free_signals", "openings".
std::vector<int> ResolveSignals(const SignalRegistry& registry,
                                const std::vector<std::string>& names, const InputLocation& where,
                                const std::string& list, bool allow_repeats);

/// Throws std::invalid_argument "FirstOrderTaylorApproximation: <Validate()>"
/// (Linearize: "Linearize: ...") before anything else for bad options.
TaylorApproximation FirstOrderTaylorApproximation(const System& system, const OperatingPoint& point,
                                                  const LinearizationRequest& request,
                                                  const LinearizeOptions& options = {});

LinearModel Linearize(const System& system, const OperatingPoint& point,
                      const LinearizationRequest& request, const LinearizeOptions& options = {});

/// At (t, x0) with nothing injected and no trim.
LinearModel Linearize(const System& system, double t, const Eigen::VectorXd& x0,
                      const LinearizationRequest& request, const LinearizeOptions& options = {});

}  // namespace lvlin
