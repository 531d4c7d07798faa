#pragma once
// Named signals of a block diagram, and the injections that linearisation and
// loop analysis apply to them.
//
// A plant is an interconnection of blocks that exchange scalar signals with
// stable dotted names (`piston1.cmd`, `nozzle.yaw`, `gnc.pitch_cmd`, see
// docs/design.md). A vector signal such as `gnc.piston_cmd` is a named group of
// scalar signals. During one evaluation a block hands every signal it
// produces to SignalValues::Route(), which
//   1. records the value the block computed  -> `computed(id)`,
//   2. if the signal is *opened*, replaces it by the injected value
//      (the feedback through this signal is cut),
//   3. adds the injected perturbation `delta` (an input point),
// and returns the value downstream blocks must use -> `used(id)`.
//
// A linearisation request therefore reads:
//   input point  "piston1.cmd"      -> perturb delta[piston1.cmd]
//   output point "nozzle.yaw"       -> measure computed(nozzle.yaw)
//   loop opening "gnc.piston_cmd"   -> opened[...] = true, opened_value = trim value
// exactly the Simulink Control Design convention. With no injection, used()
// equals computed() for every signal.

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace lvlin {

/// How the plant uses a signal's routed value.
enum class SignalUse {
  /// Downstream blocks use the routed value: the signal is an output point,
  /// an input point and a loop opening.
  kRouted,
  /// Recorded only (a state or a derived quantity no block reads through
  /// the router, e.g. nozzle.pitch): an output point, never an input point
  /// or an opening, where an injection would change nothing.
  kReadout,
};

struct SignalSpec {
  std::string name;         ///< dotted lowercase, e.g. "piston1.force"
  std::string unit;         ///< SI unit, e.g. "N"; "1" for dimensionless
  std::string description;  ///< one line, including the sign convention
  SignalUse use = SignalUse::kRouted;
};

/// The signals a plant can produce; fixed once the plant is built.
class SignalRegistry {
 public:
  /// Adds a scalar signal and returns its id. Throws std::logic_error on a
  /// duplicate name (a programming error in a block).
  int Add(std::string name, std::string unit, std::string description = {},
          SignalUse use = SignalUse::kRouted);
  /// Adds a named group (vector signal) of existing scalar signals.
  void AddGroup(std::string name, std::vector<int> members);

  int size() const { return static_cast<int>(specs_.size()); }
  const SignalSpec& spec(int id) const { return specs_.at(id); }
  const std::vector<SignalSpec>& specs() const { return specs_; }
  /// Names of the groups, in the order they were added.
  const std::vector<std::string>& group_names() const { return group_names_; }
  /// Member ids of group `name` (std::out_of_range if there is none).
  const std::vector<int>& group_members(const std::string& name) const;

  /// Id of a scalar signal, or nullopt.
  std::optional<int> Find(std::string_view name) const;
  /// Scalar ids a name stands for: one for a scalar signal, the members for a
  /// group. Throws InputError naming the unknown signal and the closest known
  /// names.
  std::vector<int> Resolve(std::string_view name) const;
  /// Resolve() for a signal that receives an injection (an input point or a
  /// loop opening, as `role` says in the message): a readout, or a group
  /// with one, throws InputError naming it and what it is.
  std::vector<int> ResolveInjectable(std::string_view name, std::string_view role) const;

 private:
  std::vector<SignalSpec> specs_;
  std::unordered_map<std::string, int> index_;
  std::unordered_map<std::string, std::vector<int>> groups_;
  std::vector<std::string> group_names_;
};

/// Openings and perturbations applied during one evaluation (all sized to
/// the registry). Default-constructed: nothing is injected.
struct SignalInjection {
  std::vector<char> opened;      ///< opened[id] != 0: computed value is replaced
  Eigen::VectorXd opened_value;  ///< value used for an opened signal
  Eigen::VectorXd delta;         ///< perturbation added to the used value

  /// An injection for `registry` with nothing opened and zero perturbation.
  static SignalInjection None(const SignalRegistry& registry);
  bool empty() const { return opened.empty(); }
};

/// Signal values of one evaluation: part of the caller's workspace, reused
/// across evaluations (no allocation after Reset).
class SignalValues {
 public:
  /// Sizes the storage for `registry` and sets the injection (may be null).
  void Reset(const SignalRegistry& registry, const SignalInjection* injection);

  /// Records `computed` for signal `id`, applies the injection and returns the
  /// value downstream blocks use.
  double Route(int id, double computed);

  double computed(int id) const { return computed_[id]; }
  double used(int id) const { return used_[id]; }
  const Eigen::VectorXd& all_computed() const { return computed_; }
  const Eigen::VectorXd& all_used() const { return used_; }

  /// Whether the caller reads the readout signals (SignalUse::kReadout)
  /// of the next evaluations (default true; Reset keeps it). An
  /// integrator's intermediate stages need the state derivative alone, and
  /// a plant may then skip a readout that costs (the slices' local
  /// angles): its computed() value is 0 after such an evaluation.
  void set_readouts_wanted(bool wanted) { readouts_wanted_ = wanted; }
  bool readouts_wanted() const { return readouts_wanted_; }

 private:
  Eigen::VectorXd computed_, used_;
  const SignalInjection* injection_ = nullptr;
  bool readouts_wanted_ = true;
};

}  // namespace lvlin
