#pragma once
// A GNC attitude channel: a controller (gain, PD, PID or a transfer function)
// in series with bending filters, whose numbers may be scheduled in flight
// time.
//
// Every number of a stage is a piecewise-linear table in flight time
// (lib/table.h, clamped outside its knots), a constant when the case does
// not schedule it. At flight time t the channel is the transfer function
// built from the numbers at t, stage by stage in the case's order:
//
//   C(s; t) = K(s; p(t)) F_1(s; p(t)) ... F_m(s; p(t))
//
// That is the frozen-time (gain-scheduled) controller: a sweep point or a
// Monte Carlo sample linearised at t sees C(s; t), and the nonlinear flight
// integrates the realisation of C(s; t) with its matrices varying in t.
// Scheduling changes numbers, never the structure: the realisation has the
// same order at every knot (CheckedOrder), and with each number linear
// between knots the order cannot change between them either (a leading
// denominator coefficient is a positive time constant or 1 / omega^2).
//
// Units are those of the builders in models/transfer_function.h: kp (1),
// kd (s), ki (1/s), tau (s), frequencies rad/s, damping ratios (1). The case
// file's `_hz` keys are converted when they are read.

#include <vector>

#include "lib/errors.h"
#include "lib/table.h"
#include "models/transfer_function.h"

namespace lvlin {

/// One stage of a channel and its numbers, in the order of its builder's
/// arguments (models/transfer_function.h).
struct GncStage {
  enum class Kind {
    kGain,              ///< (kp)
    kPd,                ///< (kp, kd_s, tau_filter_s)
    kPid,               ///< (kp, ki_1_s, kd_s, tau_filter_s)
    kTransferFunction,  ///< `fixed`; no numbers (not schedulable)
    kNotch,             ///< (omega_rad_s, zeta_num, zeta_den)
    kLowPass2,          ///< (omega_rad_s, zeta)
    kLag,               ///< (tau_s)
    kSecondOrder,       ///< (num_omega_rad_s, num_zeta, den_omega_rad_s, den_zeta)
  };
  Kind kind = Kind::kTransferFunction;
  std::vector<Table1D> numbers;  ///< one table per argument of the builder
  TransferFunction fixed;        ///< kTransferFunction only

  /// The stage's transfer function at flight time t (s). Throws InputError
  /// (without a location) when the numbers at t are not a valid stage.
  TransferFunction At(double t) const;
  /// The flight times (s) of its scheduled numbers' knots, sorted, unique.
  std::vector<double> knots() const;
  /// Builds the stage at each of its knots (or once) and throws InputError at
  /// `where`, naming the knot, when the numbers there are no valid stage.
  void CheckAtKnots(const InputLocation& where) const;
  /// The number of arguments `kind`'s builder takes.
  static int NumberCount(Kind kind);
};

class GncChannel {
 public:
  /// An unscheduled channel (implicit, so a TransferFunction is a channel).
  GncChannel(TransferFunction tf = Gain(0));  // NOLINT(google-explicit-constructor)
  /// Stages in series, the controller first. Throws std::invalid_argument
  /// when there are none or a stage has the wrong number of tables.
  explicit GncChannel(std::vector<GncStage> stages);

  /// C(s; t), the stages' product at flight time t (s).
  TransferFunction At(double t) const;
  /// True when some number has more than one knot.
  bool scheduled() const { return !knots_.empty(); }
  /// The flight times (s) of every scheduled number's knots, sorted, unique;
  /// empty when unscheduled.
  const std::vector<double>& knots() const { return knots_; }
  const std::vector<GncStage>& stages() const { return stages_; }

  /// Realises C(s; t) at every knot (or once, unscheduled) and returns the
  /// common order. Throws InputError at `where` when a knot's numbers are no
  /// valid channel (improper, a zero leading coefficient) or when the order
  /// differs between knots, naming the knots' flight times.
  int CheckedOrder(const InputLocation& where) const;

 private:
  std::vector<GncStage> stages_;
  std::vector<double> knots_;
};

}  // namespace lvlin
