#pragma once
// Numerical Jacobians of a System's tangent-space dynamics and of its signal
// outputs, with respect to tangent states and to injected signal
// perturbations (input points).
//
// ## The tangent-space dynamics
// The linear state is the tangent coordinate dx of the nonlinear state about
// the point x0 (lib/system.h):  x = Retract(x0, dx),  dx = Local(x0, x).
// Along a trajectory x(t), differentiating the chart gives
//
//     d(dx)/dt = d/dt Local(x0, x(t)) = M(x) * xdot,
//     M(x) = d Local(x0, y) / dy at y = x          (num_tangent x num_states)
//
// where xdot is System::Evaluate's derivative in the nonlinear coordinates.
// For a vector-space coordinate M is a unit row: d(dx_i)/dt = xdot_j. For an
// attitude quaternion with a body-frame chart, q = q0 * exp(dtheta/2) and
// qdot = q * (0, omega)/2, it gives
//     d(dtheta)/dt = Jr^-1(dtheta) * omega  =  omega + dtheta x omega / 2 + O(dtheta^2)
// (Jr the right Jacobian of SO(3)), the body-rate relation: at dtheta = 0 the
// attitude error grows with the body rate, and a non-zero trim rate adds the
// term -[omega0]x / 2 to the attitude rows of A. With f(dx, du) = M(x) xdot,
//
//     A = df/d(dx) = M(x0) * d xdot/d(dx)  +  [d M(Retract(x0,dx))/d(dx)] * xdot0
//
// The first term is the model's Jacobian (central differences, the costly
// part); the second is a chart term that involves only Retract and Local
// (cheap; Ridders extrapolation) and vanishes where xdot0 has no manifold
// component. Splitting them keeps finite-difference noise from the chart out
// of A. B = M(x0) * d xdot/d(du); C, D are plain output derivatives.
//
// Vector-space coordinates are detected at construction: tangent coordinate i
// whose Retract moves exactly one state component j by exactly dx_i, and
// whose Local row is the unit row e_j. Every other tangent coordinate is a
// manifold coordinate; Local's manifold rows must depend only on the state
// components no vector coordinate claims (true for a quaternion block), else
// std::logic_error.
//
// ## Steps
// Central differences: the error of (f(x+h)-f(x-h))/(2h) is h^2 |f'''|/6
// (truncation) + eps |f| / h (round-off), smallest at h ~ (3 eps)^(1/3) times
// the scale over which f varies (Numerical Recipes 5.7). lvlin takes
//     h_i = relative_step * max(step_scale_i, |x0_j|)         (tangent coordinate;
//                                                               System::step_scale,
//                                                               tangent_scale by default)
//     h_k = relative_step * max(signal_scale(k), |u0_k|)       (input signal)
// with |x0_j| only for vector coordinates, and divides by the step actually
// taken (the difference of the perturbed states as stored), so the rounding
// of x0 + h does not bias the quotient.
//
// ## Cost
// Dense central differences use 2 * (num_tangent + num_inputs) + 1 model
// evaluations. The column sets are explicit so that a coloured (Curtis-
// Powell-Reid) variant can perturb many columns per evaluation
// (linearize/sparse_jacobian.h).
//
// ## Threads
// A TangentSpaceModel's const members may be called from several threads at
// once (each evaluation has its own signal values and injection; the count
// is atomic), provided the System's const members may be too: Evaluate,
// Retract, Local on one object from several threads. The launcher plant's
// may (models/launch_vehicle_plant.h: everything an evaluation writes is its
// own or kept per thread); a System that keeps scratch space in itself must
// be linearised serially (threads = 1 below).
//
// The Jacobian functions below take `threads` (lib/parallel_for.h: 0 every
// core, 1 serial, the default; std::invalid_argument "<function>: threads
// must be >= 0, got -1" below 0) and evaluate their columns on that many
// threads, each column into its own slot with the same floating-point
// operations as the serial run: the Jacobians and the evaluation counts are
// bit-identical whatever the count. An exception from a column is rethrown
// once the other threads have stopped (that of the first failing column).

#include <Eigen/Dense>
#include <atomic>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "lib/system.h"
#include "linearize/operating_point.h"
#include "linearize/ridders.h"

namespace lvlin {

struct NumericalJacobianOptions {
  /// Central-difference step relative to each variable's scale: cbrt(eps)
  /// ~ 6.1e-6 balances truncation (h^2) against round-off (eps/h) for a
  /// function that varies on the variable's scale (see above). Never below
  /// sqrt(eps) ~ 1.5e-8, where round-off would dominate any smooth function.
  double relative_step = 6.0554544523933395e-06;  // cbrt(DBL_EPSILON)
  /// Scale [SI] of an injected signal by its unit, used when the signal is
  /// small at the point: angles 1e-2 rad (half a degree, the size of nozzle
  /// deflections), lengths 1e-2 m (a piston stroke is ~0.1 m), speeds 1 m/s
  /// (wind and gust), forces 1e3 N, torques 1e3 N*m, dimensionless 1e-2.
  std::map<std::string, double> scale_by_unit = {
      {"rad", 1e-2}, {"m", 1e-2}, {"m/s", 1.0}, {"rad/s", 1e-2},
      {"N", 1e3},    {"N*m", 1e3}, {"1", 1e-2}};
  /// Scale of a signal whose unit is not in scale_by_unit.
  double default_signal_scale = 1.0;
  /// Per-signal override of the scale [SI], by scalar signal name.
  std::map<std::string, double> scale_by_signal;
  /// Ridders settings for the chart terms (and for RiddersJacobians()).
  RiddersOptions ridders;
  /// Ridders' first step relative to the variable's scale: "large", the scale
  /// over which the function varies, as dfridr wants (it shrinks by ~21).
  double ridders_initial_step = 0.1;
  /// "" or the first bad field (lib/option_check.h): relative_step in
  /// [sqrt(eps), 1], every scale (by unit, default, by signal) positive,
  /// ridders valid, ridders_initial_step positive.
  std::string Validate() const;
};

/// The map a linearisation differentiates, at a fixed operating point:
///     (dx, du) -> (f, y),  f = d(dx)/dt = M(x) xdot(t, x, u0 + du),  x = Retract(x0, dx)
///     y = computed values of the output signals
/// dx has size num_tangent(); du has one entry per input signal (added to the
/// signal's used value through SignalInjection::delta on top of the point's
/// injection). Input, output and opening ids are scalar signal ids of
/// system.signals(); an opened signal is frozen at its used value at the point.
class TangentSpaceModel {
 public:
  /// Throws std::invalid_argument if the options are not valid
  /// ("TangentSpaceModel: <Validate()>"), x has the wrong size, an id is out
  /// of range, or the point's injection is not sized to the registry.
  TangentSpaceModel(const System& system, const OperatingPoint& point, std::vector<int> input_ids,
                    std::vector<int> output_ids, const std::vector<int>& opening_ids,
                    const NumericalJacobianOptions& options = {});

  const System& system() const { return system_; }
  int num_tangent() const { return system_.num_tangent(); }
  int num_inputs() const { return static_cast<int>(input_ids_.size()); }
  int num_outputs() const { return static_cast<int>(output_ids_.size()); }
  const std::vector<int>& input_ids() const { return input_ids_; }
  const std::vector<int>& output_ids() const { return output_ids_; }

  /// Nonlinear state x0 and the injection applied at the point (openings set).
  const Eigen::VectorXd& x0() const { return x0_; }
  const SignalInjection& injection() const { return injection_; }
  /// Used values of the input signals and outputs y0 at the point.
  const Eigen::VectorXd& u0() const { return u0_; }
  const Eigen::VectorXd& y0() const { return y0_; }
  /// Tangent rate f0 = M(x0) xdot0 at the point (the affine offset) [unit/s].
  const Eigen::VectorXd& f0() const { return f0_; }
  /// Ambient state derivative xdot0 at the point.
  const Eigen::VectorXd& xdot0() const { return xdot0_; }
  /// tangent_scale(x0) and the central-difference steps.
  const Eigen::VectorXd& tangent_scale() const { return scale_; }
  const Eigen::VectorXd& tangent_steps() const { return tangent_steps_; }
  const Eigen::VectorXd& input_steps() const { return input_steps_; }
  /// Scale [SI] of each input signal (for trim scaling).
  const Eigen::VectorXd& input_scale() const { return input_scale_; }
  /// State component of vector coordinate i, or -1 for a manifold coordinate.
  const std::vector<int>& vector_state_of_tangent() const { return vector_state_; }

  /// M(x0) = dLocal(x0, y)/dy at y = x0 (num_tangent x num_states).
  const Eigen::MatrixXd& chart_derivative() const { return m0_; }
  /// Chart term [dM(Retract(x0,dx))/d(dx)] * xdot0 (num_tangent x num_tangent).
  const Eigen::MatrixXd& chart_rate_term() const { return chart_term_; }

  /// Ambient derivative and outputs at Retract(x0, dx) with input deltas du.
  /// Counts one model evaluation.
  void EvaluateAmbient(const Eigen::VectorXd& dx, const Eigen::VectorXd& du, Eigen::VectorXd* xdot,
                       Eigen::VectorXd* y, Eigen::VectorXd* state = nullptr,
                       Eigen::VectorXd* used_inputs = nullptr) const;
  /// Tangent rate f = M(x) xdot at Retract(x0, dx), with M(x) xdot taken by
  /// Ridders on the chart (one model evaluation). For checks; the Jacobians
  /// use the split form above.
  void EvaluateTangent(const Eigen::VectorXd& dx, const Eigen::VectorXd& du, Eigen::VectorXd* f,
                       Eigen::VectorXd* y) const;

  /// Model evaluations so far (including the one at the point), from every
  /// thread.
  long evaluations() const { return evaluations_.value(); }

 private:
  // The constructor's steps, in its order (numerical_jacobian.cpp).
  // Throws std::invalid_argument for a state of the wrong size, an id out of
  // range or an input listed twice.
  void CheckStateAndIds(const std::vector<int>& opening_ids) const;
  // injection_ = the point's (None when empty); throws if not sized to the registry.
  void SetInjection(const SignalInjection& point_injection);
  // The one evaluation at the point: xdot0_, the openings frozen at their
  // used values there, u0_, y0_.
  void EvaluateAtPoint(const std::vector<int>& opening_ids);
  // vector_state_, manifold_rows_, manifold_cols_ from central differences
  // of Local at x0 and a Retract check (needs scale_); throws
  // std::logic_error when a manifold row depends on a vector component.
  void FindVectorCoordinates();
  // m0_ = M(x0) and f0_ = M(x0) xdot0.
  void ComputeChartDerivative();
  // chart_term_ (zero unless xdot0 has a manifold component).
  void ComputeChartRateTerm();
  // tangent_steps_ from System::step_scale.
  void ComputeTangentSteps();
  // input_scale_ and input_steps_ from the options and u0_.
  void ComputeInputScalesAndSteps();
  Eigen::VectorXd ChartDirectional(const Eigen::VectorXd& x, const Eigen::VectorXd& v) const;

  const System& system_;
  double t_;
  NumericalJacobianOptions options_;
  Eigen::VectorXd x0_;
  SignalInjection injection_;
  std::vector<int> input_ids_, output_ids_;
  std::vector<int> vector_state_;                   // per tangent coordinate
  std::vector<int> manifold_rows_, manifold_cols_;  // tangent rows, state columns
  Eigen::VectorXd scale_, tangent_steps_, input_steps_, input_scale_;
  Eigen::VectorXd u0_, y0_, f0_, xdot0_;
  Eigen::MatrixXd m0_, chart_term_;
  // The evaluation count, bumped by concurrent evaluations; a copy (the
  // trim keeps its current model in a std::optional) takes its value.
  class Counter {
   public:
    Counter() = default;
    Counter(const Counter& other) : n_(other.value()) {}
    Counter& operator=(const Counter& other) {
      n_.store(other.value(), std::memory_order_relaxed);
      return *this;
    }
    void Add() const { n_.fetch_add(1, std::memory_order_relaxed); }
    long value() const { return n_.load(std::memory_order_relaxed); }

   private:
    mutable std::atomic<long> n_{0};
  };
  Counter evaluations_;
};

/// Jacobians of the tangent-space model at its point, for chosen columns.
///
/// | matrix | rows x cols                     | meaning           |
/// |--------|---------------------------------|-------------------|
/// | A      | num_tangent x state_columns     | df/d(dx)          |
/// | B      | num_tangent x input_columns     | df/d(du)          |
/// | C      | num_outputs x state_columns     | dy/d(dx)          |
/// | D      | num_outputs x input_columns     | dy/d(du)          |
struct TangentJacobians {
  Eigen::MatrixXd A, B, C, D;
  /// Error estimates (Ridders only; empty for central differences).
  Eigen::MatrixXd A_error, B_error, C_error, D_error;
  long evaluations = 0;  ///< model evaluations this call used
};

/// All columns: 0..num_tangent-1 and 0..num_inputs-1.
std::vector<int> AllColumns(int n);

/// Steps on either side of v such that v + *hp and v - *hm are exactly the
/// stored perturbed values, so a difference quotient divides by the step
/// actually taken (h itself where rounding leaves no step). The dense and
/// the sparse (linearize/sparse_jacobian.h) central differences share it.
void RepresentableSteps(double v, double h, double* hp, double* hm);

/// Central differences with the model's per-variable steps; uses
/// 2 * (|state_columns| + |input_columns|) model evaluations, the columns on
/// `threads` threads (see "Threads" above). Throws std::invalid_argument for
/// a column out of range or threads < 0, before any evaluation.
TangentJacobians CentralDifferenceJacobians(const TangentSpaceModel& model,
                                            const std::vector<int>& state_columns,
                                            const std::vector<int>& input_columns, int threads = 1);
TangentJacobians CentralDifferenceJacobians(const TangentSpaceModel& model, int threads = 1);

/// Ridders extrapolation on f(dx) = M(x) xdot and y(dx) column by column
/// (the chart derivative itself by an inner Ridders), starting at
/// options.ridders_initial_step times each variable's tangent (or signal)
/// scale. Like every derivative, meaningful only where the model is smooth
/// (not at a knot of a piecewise-linear table). Independent of
/// the split form used by CentralDifferenceJacobians; up to 2 * table_size
/// model evaluations per column. Fills the *_error matrices. The columns run
/// on `threads` threads (see "Threads" above). Throws std::invalid_argument
/// "RiddersJacobians: <Validate()>" for bad options or threads < 0.
TangentJacobians RiddersJacobians(const TangentSpaceModel& model,
                                  const NumericalJacobianOptions& options = {}, int threads = 1);

}  // namespace lvlin
