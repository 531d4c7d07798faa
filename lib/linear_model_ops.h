#pragma once
// Checks, signal look-up and block-diagram connections of LinearModels.
//
// A LinearModel (lib/linear_model.h) is
//     dx/dt = A x + B u,   y = C x + D u
// | matrix | rows x cols |   names / units
// |--------|-------------|   state_names,  state_units  : n each
// | A      | n x n       |   input_names,  input_units  : m each
// | B      | n x m       |   output_names, output_units : p each
// | C      | p x n       |
// | D      | p x m       |
//
// Every model handed to analysis/ or written by lib/model_io.h passes
// ValidateLinearModel(). Connections follow Simulink / Drake DiagramBuilder:
// signals are connected by *name*, an output driving an input. Nothing is
// lost in a connection: the result keeps every input and every output of the
// parts, states first-part first. An input that a connection drives stays an
// input of the result and becomes a summing point, u = u_external + (driving
// signal), so a reference, a disturbance or a loop-breaking perturbation can
// still be injected there. Use SelectSubsystem() to keep only what you need.
//
// All errors about user data throw lvlin::InputError with the names involved.

#include <string>
#include <string_view>
#include <vector>

#include "lib/errors.h"
#include "lib/linear_model.h"

namespace lvlin {

/// Checks that `model` is well formed; `source` (the file, case or a short
/// description such as "feedback plant") prefixes every message:
///  - A square, B with n rows, C with n columns, D p x m:
///      "model.mat: A is 3x4, must be square"
///      "model.mat: B has 3 rows but A is 4x4"
///      "model.mat: C has 3 columns but A is 4x4"
///      "model.mat: D is 2x3 but C has 2 rows and B has 1 column (expected 2x1)"
///  - exactly n state, m input, p output names and units, names non-empty and
///    unique within their kind:
///      "model.mat: 3 state names for 4 states"
///      "model.mat: 1 input unit for 2 inputs"
///      "model.mat: output 2 has an empty name"
///      "model.mat: input name 'u1' is used twice (inputs 1 and 3)"
///  - every entry finite:  "model.mat: A(3,2) is NaN", "model.mat: D(1,1) is -Inf"
///  - an operating point, when present, of the model's sizes, with one
///    unique name per x0 entry and finite entries:
///      "model.mat: operating point u0 has 1 entry for 2 inputs"
///      "model.mat: operating point y0(2) is NaN"
/// Indices in messages are 1-based, as users and MATLAB count.
/// Throws InputError at the first problem found, in the order above.
void ValidateLinearModel(const LinearModel& model, const std::string& source);

/// Size limits of the model readers (.mat, Matrix Market, JSON), so that a
/// malformed header cannot make lvlin allocate terabytes: a header may claim
/// at most kMaxReaderSignals rows or columns for one matrix (each becomes a
/// named signal or state: a 0 x 10^8 matrix holds no entry but would be 10^8
/// names, 6 GB with their units), nor kMaxReaderSize entries for a matrix
/// whose entries the file does not all store (sparse forms, converted to
/// dense; D = [], zeros of C's rows by B's columns).
inline constexpr long long kMaxReaderSize = 100'000'000;
inline constexpr long long kMaxReaderSignals = 1'000'000;

/// Throws InputError at `where` if a `rows` x `cols` matrix called `name`
/// breaks kMaxReaderSignals or kMaxReaderSize; `entries_stored`: the file
/// holds every entry (so only rows and columns are limited). Messages:
///   "A is 200000000x0, more than lvlin's limit of 1000000 rows per matrix"
///   "A is 100000x100000 (10000000000 entries, sparse), more than lvlin's limit
///    of 100000000 entries per matrix not stored entry by entry"
void CheckReaderSize(long long rows, long long cols, bool entries_stored, const std::string& name,
                     const InputLocation& where);

/// Other tools write D = [] for "no feed-through": an empty model.D becomes
/// the zeros of C's rows by B's columns, after CheckReaderSize of that size
/// as `name` at `where` (those zeros are not stored in the file).
void ZeroFeedthroughIfEmpty(LinearModel& model, const std::string& name, const InputLocation& where);

/// Fills every *empty* name list with the defaults x1..xn, u1..um, y1..yp and
/// every empty unit list with n/m/p empty strings (unit unknown), as other
/// tools' A,B,C,D-only files need. Lists that are present are left alone.
void FillDefaultNames(LinearModel& model);

/// Index (0-based) of a signal given by name or by 1-based index, as a user
/// writes it on the command line ("nozzle.yaw" or "2"). An exact name match
/// wins; otherwise text made of digits (optionally with a leading '-') is an
/// index. `kind` is "input", "output" or "state" and appears in messages:
///   "model.mat: unknown input 'nozle.yaw'; closest known: nozzle.yaw nozzle.pitch"
///   "model.mat: input index 5 out of range 1..2"
///   "model.mat: input index 1 out of range (the model has no inputs)"
/// (no "source: " prefix when `source` is empty). Throws InputError.
int ResolveSignalIndex(const std::vector<std::string>& names, std::string_view name_or_1based_index,
                       std::string_view kind, const std::string& source);

/// The sub-system from the named `inputs` to the named `outputs` (in the
/// given order; names or 1-based indices as in ResolveSignalIndex), keeping
/// every state: A unchanged, B and D columns and C and D rows selected.
/// An empty list keeps all inputs (or all outputs). Unknown names throw
/// InputError prefixed with `source` (default: model.provenance.source;
/// the CLI passes the file the user named, since a re-imported export keeps
/// the case file it came from as its provenance).
LinearModel SelectSubsystem(const LinearModel& model, const std::vector<std::string>& inputs,
                            const std::vector<std::string>& outputs, const std::string& source);
LinearModel SelectSubsystem(const LinearModel& model, const std::vector<std::string>& inputs,
                            const std::vector<std::string>& outputs);

/// One wire of a connection: the output named `output` drives the input named
/// `input` (names, not indices).
struct SignalConnection {
  std::string output;
  std::string input;
};

/// Block-diagonal stack of two models: x = [x_a; x_b], u = [u_a; u_b],
/// y = [y_a; y_b]. Each part must pass ValidateLinearModel (messages
/// prefixed "append, first model" / "append, second model"; Series and
/// Feedback say "series, first model", "feedback plant", "feedback controller").
/// Names of each kind must stay unique across a and b
/// (InputError "append: state name 'x1' is used twice (states 1 and 3)");
/// rename with PrefixSignalNames() first when the parts share names.
LinearModel Append(const LinearModel& a, const LinearModel& b);

/// Closes wires inside one model: each input `input` becomes
///     u_input = u_input,external + gain * y_output.
/// With K (m x p) holding the gains, u = r + K y and y = C x + D u give
///     M = (I_p - D K)^-1,  A_cl = A + B K M C,  B_cl = B (I_m + K M D),
///     C_cl = M C,          D_cl = M D,
/// inputs r and outputs y named as before. Throws InputError
/// "<where>: algebraic loop: I - D*K is singular through ..." when
/// direct feed-through closes on itself with unit loop gain, and when an
/// input is driven twice or a name is unknown (messages prefixed by `where`).
LinearModel CloseConnections(const LinearModel& model, const std::vector<SignalConnection>& wires,
                             double gain, const std::string& where);

/// Series connection `first` -> `second`: each wire takes an output of
/// `first` to an input of `second` (an output may drive several inputs, an
/// input is driven at most once). Equals CloseConnections(Append(first,
/// second), wires, +1). States [x_first; x_second]; inputs and outputs are
/// those of both parts (a driven input of `second` is a summing point);
/// keep e.g. only first's inputs and second's outputs with SelectSubsystem()
/// to get MATLAB's series(). Throws InputError "series: unknown output 'y9'
/// of the first model; closest known: ..." and the like.
LinearModel Series(const LinearModel& first, const LinearModel& second,
                   const std::vector<SignalConnection>& first_to_second);

/// Feedback loop of `plant` and `controller`:
///     u_controller[input] = u_ext + y_plant[output]         (plant_to_controller)
///     u_plant[input]      = u_ext + sign * y_ctrl[output]   (controller_to_plant)
/// sign = -1 is negative feedback (MATLAB's feedback() default), +1 positive;
/// any other value throws std::invalid_argument. States [x_plant; x_ctrl],
/// inputs [u_plant; u_ctrl], outputs [y_plant; y_ctrl], names unique across
/// both (see Append). Example: plant 1/s (x' = u, y = x), controller gain k,
/// sign -1  ->  A_cl = -k, a first-order closed loop with time constant 1/k.
LinearModel Feedback(const LinearModel& plant, const LinearModel& controller,
                     const std::vector<SignalConnection>& plant_to_controller,
                     const std::vector<SignalConnection>& controller_to_plant, double sign = -1.0);

/// Returns `model` with `prefix` put before every state, input and output
/// name ("ctrl." + "u1" -> "ctrl.u1"), to make names unique before Append().
LinearModel PrefixSignalNames(const LinearModel& model, const std::string& prefix);

}  // namespace lvlin
