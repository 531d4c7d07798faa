#pragma once
// System: the interface between a nonlinear plant (models/) and the trim and
// linearisation algorithms (linearize/).
//
// The state x (size num_states()) may live on a manifold: the launcher's
// attitude is a unit quaternion. Linearisation works in tangent coordinates
// dx (size num_tangent()), one per linear state, through the pair
//     Retract(x, dx) = x (+) dx      (e.g. q * exp(dtheta/2) for an attitude)
//     Local(x0, x1)  = x1 (-) x0     (its inverse: Local(x, Retract(x, dx)) = dx)
// For a vector space both are plain addition and subtraction.
//
// Evaluate() computes the state derivative dx/dt in the nonlinear
// coordinates (the quaternion's derivative, not the body rate) together with
// every signal of the block diagram, applying the openings and perturbations
// in `injection` (see lib/signals.h). It must be a pure function of its
// arguments: the same (t, x, injection) gives the same result, so finite
// differences and parallel evaluation are safe. Scratch space lives in the
// caller's SignalValues.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "lib/signals.h"

namespace lvlin {

class System {
 public:
  virtual ~System() = default;

  /// Size of the nonlinear state vector x.
  virtual int num_states() const = 0;
  /// Size of the tangent (linear) state vector dx.
  virtual int num_tangent() const = 0;
  /// Name, unit and meaning of each tangent coordinate (size num_tangent()).
  virtual const std::vector<SignalSpec>& tangent_specs() const = 0;
  /// Name, unit and meaning of each entry of the nonlinear state x (size
  /// num_states()), e.g. for an exported operating point. Default: the
  /// tangent specs when the sizes agree, else x1..xN without unit.
  virtual std::vector<SignalSpec> state_specs() const {
    if (num_states() == num_tangent()) return tangent_specs();
    std::vector<SignalSpec> specs;
    for (int i = 1; i <= num_states(); ++i) specs.push_back({"x" + std::to_string(i), "", "state entry"});
    return specs;
  }
  /// A characteristic size of each tangent coordinate in its SI unit (e.g.
  /// 1e-2 rad for an angle, 1 m/s for a speed), used to scale finite-
  /// difference steps and trim residuals. Size num_tangent().
  virtual Eigen::VectorXd tangent_scale(const Eigen::VectorXd& x) const = 0;
  /// The size over which the dynamics vary along each tangent coordinate,
  /// for the finite-difference steps alone (the trim keeps tangent_scale
  /// for its residuals and variables). Default: tangent_scale. A system
  /// whose coordinates enter its outputs with very different gains (a
  /// companion-form controller) gives each its own; `t` (s) is the time of
  /// the point, for a system whose coordinates' gains vary in time.
  virtual Eigen::VectorXd step_scale(double /*t*/, const Eigen::VectorXd& x) const { return tangent_scale(x); }

  /// x (+) dx. Default: x + dx (requires num_states() == num_tangent()).
  virtual Eigen::VectorXd Retract(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const {
    return x + dx;
  }
  /// x1 (-) x0. Default: x1 - x0.
  virtual Eigen::VectorXd Local(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1) const {
    return x1 - x0;
  }

  /// Signals the plant routes (input points, output points, openings).
  virtual const SignalRegistry& signals() const = 0;

  /// State derivative `xdot` (size num_states()) at flight time t [s] and
  /// state x; fills `values` with every signal. `injection` may be null.
  virtual void Evaluate(double t, const Eigen::VectorXd& x, const SignalInjection* injection,
                        SignalValues* values, Eigen::VectorXd* xdot) const = 0;
};

}  // namespace lvlin
