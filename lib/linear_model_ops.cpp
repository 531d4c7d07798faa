#include "lib/linear_model_ops.h"

#include <charconv>
#include <cmath>
#include <map>
#include <stdexcept>

#include "lib/closest_names.h"
#include "lib/errors.h"
#include "lib/format_number.h"

namespace lvlin {
namespace {

std::string Dims(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

std::string Plural(std::string_view kind) { return std::string(kind) + "s"; }

void CheckCount(const std::vector<std::string>& list, int expected, std::string_view kind,
                std::string_view what, const std::string& source) {
  if (static_cast<int>(list.size()) != expected)
    ThrowFileError(source, Counted(static_cast<long long>(list.size()), std::string(kind) + " " + std::string(what)) +
                               " for " + Counted(expected, std::string(kind)));
}

void CheckNames(const std::vector<std::string>& names, std::string_view kind, const std::string& source) {
  std::map<std::string, int> seen;
  for (size_t i = 0; i < names.size(); ++i) {
    const int k = static_cast<int>(i) + 1;
    if (names[i].empty()) ThrowFileError(source, std::string(kind) + " " + std::to_string(k) + " has an empty name");
    auto [it, fresh] = seen.emplace(names[i], k);
    if (!fresh)
      ThrowFileError(source, std::string(kind) + " name '" + names[i] + "' is used twice (" + Plural(kind) + " " +
                                 std::to_string(it->second) + " and " + std::to_string(k) + ")");
  }
}

void CheckFiniteMatrix(const Eigen::MatrixXd& m, const char* name, const std::string& source) {
  // Column-major scan, so the first bad entry reported is the one MATLAB's
  // find() would report first.
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double v = m(i, j);
      if (std::isfinite(v)) continue;
      const std::string what = std::isnan(v) ? "NaN" : (v > 0 ? "Inf" : "-Inf");
      ThrowFileError(source, std::string(name) + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ") is " + what);
    }
}


// Looks a name up; unknown -> InputError "<source>: unknown <kind> '<name>'<owner>; closest known: ...".
void CheckFiniteVector(const Eigen::VectorXd& v, const std::string& name, const std::string& source) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v(i)))
      ThrowFileError(source, name + "(" + std::to_string(i + 1) + ") is " + (std::isnan(v(i)) ? "NaN" : v(i) > 0 ? "Inf" : "-Inf"));
}

// The operating point's vectors match the model's sizes and are finite
// (every form stores them as numbers; JSON has no NaN).
void CheckOperatingPoint(const ModelOperatingPoint& op, const LinearModel& model, const std::string& source) {
  auto size = [&](const Eigen::VectorXd& v, const char* name, long long expected, const char* kind) {
    if (v.size() != expected)
      ThrowFileError(source, std::string("operating point ") + name + " has " + Counted(v.size(), "entry", "entries") +
                                 " for " + Counted(expected, kind));
  };
  size(op.u0, "u0", model.num_inputs(), "input");
  size(op.y0, "y0", model.num_outputs(), "output");
  size(op.residual, "residual", model.num_states(), "state");
  const auto n0 = static_cast<long long>(op.x0.size());
  if (static_cast<long long>(op.x0_names.size()) != n0 || static_cast<long long>(op.x0_units.size()) != n0)
    ThrowFileError(source, "operating point x0 has " + Counted(n0, "entry", "entries") + " but " +
                               Counted(static_cast<long long>(op.x0_names.size()), "name") + " and " +
                               Counted(static_cast<long long>(op.x0_units.size()), "unit"));
  CheckNames(op.x0_names, "operating point x0 entry", source);
  if (!std::isfinite(op.t_s) && !std::isnan(op.t_s)) ThrowFileError(source, "operating point t_s is infinite");
  CheckFiniteVector(op.x0, "operating point x0", source);
  CheckFiniteVector(op.u0, "operating point u0", source);
  CheckFiniteVector(op.y0, "operating point y0", source);
  CheckFiniteVector(op.residual, "operating point residual", source);
}

int ResolveName(const std::vector<std::string>& names, std::string_view name, std::string_view kind,
                std::string_view owner, const std::string& source) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string msg = "unknown " + std::string(kind) + " '" + std::string(name) + "'" + std::string(owner);
  const std::string hint = ClosestKnownHint(name, names);
  msg += hint.empty() ? " (the model has no " + Plural(kind) + ")" : hint;
  ThrowFileError(source, msg);
}

void AppendNames(std::vector<std::string>& out, const std::vector<std::string>& a,
                 const std::vector<std::string>& b) {
  out = a;
  out.insert(out.end(), b.begin(), b.end());
}

Eigen::MatrixXd BlockDiagonal(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(a.rows() + b.rows(), a.cols() + b.cols());
  // An empty block is skipped: Eigen's Block of an empty matrix offsets its
  // null data pointer (undefined behaviour UBSan reports).
  if (a.size() > 0) out.topLeftCorner(a.rows(), a.cols()) = a;
  if (b.size() > 0) out.bottomRightCorner(b.rows(), b.cols()) = b;
  return out;
}

struct Wire {
  int output;  // 0-based output index in the appended model
  int input;   // 0-based input index in the appended model
  double gain;
};

// u = r + K y closed on the appended model (see CloseConnections in the header).
LinearModel CloseWires(const LinearModel& model, const std::vector<Wire>& wires, const std::string& where) {
  const int m = model.num_inputs(), p = model.num_outputs();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(m, p);
  std::vector<int> driver(m, -1);
  for (const Wire& w : wires) {
    if (driver[w.input] >= 0)
      ThrowFileError(where, "input '" + model.input_names[w.input] + "' is driven twice (by '" +
                                model.output_names[driver[w.input]] + "' and '" + model.output_names[w.output] + "')");
    driver[w.input] = w.output;
    K(w.input, w.output) = w.gain;
  }
  const Eigen::MatrixXd I_DK = Eigen::MatrixXd::Identity(p, p) - model.D * K;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(I_DK);
  if (p > 0 && !lu.isInvertible()) {
    std::string through;
    for (const Wire& w : wires)
      if (model.D.col(w.input).cwiseAbs().maxCoeff() != 0.0)
        through += " " + model.output_names[w.output] + "->" + model.input_names[w.input];
    ThrowFileError(where, "algebraic loop: I - D*K is singular through" + through);
  }
  const Eigen::MatrixXd M = p > 0 ? lu.inverse() : Eigen::MatrixXd(0, 0);
  LinearModel out = model;
  if (wires.empty()) return out;
  const Eigen::MatrixXd KM = K * M;
  out.A = model.A + model.B * KM * model.C;
  out.B = model.B * (Eigen::MatrixXd::Identity(m, m) + KM * model.D);
  out.C = M * model.C;
  out.D = M * model.D;
  return out;
}

std::vector<Wire> ResolveWires(const LinearModel& from, const LinearModel& to, int to_input_offset,
                               int from_output_offset, const std::vector<SignalConnection>& conns,
                               double gain, std::string_view from_owner, std::string_view to_owner,
                               const std::string& where) {
  std::vector<Wire> wires;
  for (const auto& c : conns) {
    const int o = ResolveName(from.output_names, c.output, "output", from_owner, where);
    const int i = ResolveName(to.input_names, c.input, "input", to_owner, where);
    wires.push_back({o + from_output_offset, i + to_input_offset, gain});
  }
  return wires;
}

}  // namespace

void ValidateLinearModel(const LinearModel& model, const std::string& source) {
  const auto& A = model.A;
  if (A.rows() != A.cols()) ThrowFileError(source, "A is " + Dims(A) + ", must be square");
  if (model.B.rows() != A.rows())
    ThrowFileError(source, "B has " + Counted(model.B.rows(), "row") + " but A is " + Dims(A));
  if (model.C.cols() != A.rows())
    ThrowFileError(source, "C has " + Counted(model.C.cols(), "column") + " but A is " + Dims(A));
  if (model.D.rows() != model.C.rows() || model.D.cols() != model.B.cols())
    ThrowFileError(source, "D is " + Dims(model.D) + " but C has " + Counted(model.C.rows(), "row") + " and B has " +
                               Counted(model.B.cols(), "column") + " (expected " + std::to_string(model.C.rows()) +
                               "x" + std::to_string(model.B.cols()) + ")");
  const int n = model.num_states(), m = model.num_inputs(), p = model.num_outputs();
  CheckCount(model.state_names, n, "state", "name", source);
  CheckCount(model.input_names, m, "input", "name", source);
  CheckCount(model.output_names, p, "output", "name", source);
  CheckCount(model.state_units, n, "state", "unit", source);
  CheckCount(model.input_units, m, "input", "unit", source);
  CheckCount(model.output_units, p, "output", "unit", source);
  CheckNames(model.state_names, "state", source);
  CheckNames(model.input_names, "input", source);
  CheckNames(model.output_names, "output", source);
  CheckFiniteMatrix(model.A, "A", source);
  CheckFiniteMatrix(model.B, "B", source);
  CheckFiniteMatrix(model.C, "C", source);
  CheckFiniteMatrix(model.D, "D", source);
  if (model.operating_point) CheckOperatingPoint(*model.operating_point, model, source);
}

void CheckReaderSize(long long rows, long long cols, bool entries_stored, const std::string& name,
                     const InputLocation& where) {
  const std::string shape = name + " is " + std::to_string(rows) + "x" + std::to_string(cols);
  const std::string signals = ", more than lvlin's limit of " + std::to_string(kMaxReaderSignals) + " ";
  if (rows > kMaxReaderSignals) throw InputError(where, shape + signals + "rows per matrix");
  if (cols > kMaxReaderSignals) throw InputError(where, shape + signals + "columns per matrix");
  if (entries_stored || rows * cols <= kMaxReaderSize) return;
  throw InputError(where, shape + " (" + std::to_string(rows * cols) + " entries, sparse)" +
                              ", more than lvlin's limit of " + std::to_string(kMaxReaderSize) +
                              " entries per matrix not stored entry by entry");
}

void ZeroFeedthroughIfEmpty(LinearModel& model, const std::string& name, const InputLocation& where) {
  if (model.D.size() != 0) return;
  CheckReaderSize(model.C.rows(), model.B.cols(), false, name, where);
  model.D = Eigen::MatrixXd::Zero(model.C.rows(), model.B.cols());
}

void FillDefaultNames(LinearModel& model) {
  auto fill = [](std::vector<std::string>& names, std::vector<std::string>& units, Eigen::Index count,
                 const char* letter) {
    if (names.empty())
      for (Eigen::Index i = 1; i <= count; ++i) names.push_back(letter + std::to_string(i));
    if (units.empty()) units.assign(static_cast<size_t>(count), std::string());
  };
  fill(model.state_names, model.state_units, model.A.rows(), "x");
  fill(model.input_names, model.input_units, model.B.cols(), "u");
  fill(model.output_names, model.output_units, model.C.rows(), "y");
}

int ResolveSignalIndex(const std::vector<std::string>& names, std::string_view text, std::string_view kind,
                       const std::string& source) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == text) return static_cast<int>(i);
  const bool negative = !text.empty() && text.front() == '-';
  const std::string_view digits = negative ? text.substr(1) : text;
  const bool is_index = !digits.empty() && digits.find_first_not_of("0123456789") == std::string_view::npos;
  if (!is_index) return ResolveName(names, text, kind, "", source);
  long long k = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), k);
  const bool in_range = ec == std::errc() && ptr == digits.data() + digits.size() && !negative && k >= 1 &&
                        k <= static_cast<long long>(names.size());
  if (in_range) return static_cast<int>(k - 1);
  std::string msg = std::string(kind) + " index " + std::string(text) + " out of range ";
  msg += names.empty() ? "(the model has no " + Plural(kind) + ")" : "1.." + std::to_string(names.size());
  ThrowFileError(source, msg);
}

LinearModel SelectSubsystem(const LinearModel& model, const std::vector<std::string>& inputs,
                            const std::vector<std::string>& outputs) {
  return SelectSubsystem(model, inputs, outputs, model.provenance.source);
}

LinearModel SelectSubsystem(const LinearModel& model, const std::vector<std::string>& inputs,
                            const std::vector<std::string>& outputs, const std::string& source) {
  std::vector<int> in, out;
  for (const auto& s : inputs) in.push_back(ResolveSignalIndex(model.input_names, s, "input", source));
  for (const auto& s : outputs) out.push_back(ResolveSignalIndex(model.output_names, s, "output", source));
  if (inputs.empty())
    for (int j = 0; j < model.num_inputs(); ++j) in.push_back(j);
  if (outputs.empty())
    for (int i = 0; i < model.num_outputs(); ++i) out.push_back(i);
  LinearModel sub;
  sub.A = model.A;
  sub.B = model.B(Eigen::all, in);
  sub.C = model.C(out, Eigen::all);
  sub.D = model.D(out, in);
  sub.state_names = model.state_names;
  sub.state_units = model.state_units;
  for (int j : in) {
    sub.input_names.push_back(model.input_names.at(j));
    sub.input_units.push_back(j < static_cast<int>(model.input_units.size()) ? model.input_units[j] : "");
  }
  for (int i : out) {
    sub.output_names.push_back(model.output_names.at(i));
    sub.output_units.push_back(i < static_cast<int>(model.output_units.size()) ? model.output_units[i] : "");
  }
  sub.provenance = model.provenance;
  if (model.operating_point) {
    sub.operating_point = model.operating_point;
    sub.operating_point->u0 = model.operating_point->u0(in);
    sub.operating_point->y0 = model.operating_point->y0(out);
  }
  return sub;
}

LinearModel Append(const LinearModel& a, const LinearModel& b) {
  ValidateLinearModel(a, "append, first model");
  ValidateLinearModel(b, "append, second model");
  LinearModel out;
  out.A = BlockDiagonal(a.A, b.A);
  out.B = BlockDiagonal(a.B, b.B);
  out.C = BlockDiagonal(a.C, b.C);
  out.D = BlockDiagonal(a.D, b.D);
  AppendNames(out.state_names, a.state_names, b.state_names);
  AppendNames(out.input_names, a.input_names, b.input_names);
  AppendNames(out.output_names, a.output_names, b.output_names);
  AppendNames(out.state_units, a.state_units, b.state_units);
  AppendNames(out.input_units, a.input_units, b.input_units);
  AppendNames(out.output_units, a.output_units, b.output_units);
  CheckNames(out.state_names, "state", "append");
  CheckNames(out.input_names, "input", "append");
  CheckNames(out.output_names, "output", "append");
  out.provenance = Provenance{};
  out.provenance.notes = "append of [" + a.provenance.source + "] and [" + b.provenance.source + "]";
  return out;
}

LinearModel CloseConnections(const LinearModel& model, const std::vector<SignalConnection>& wires, double gain,
                             const std::string& where) {
  ValidateLinearModel(model, where);
  return CloseWires(model, ResolveWires(model, model, 0, 0, wires, gain, "", "", where), where);
}

LinearModel Series(const LinearModel& first, const LinearModel& second,
                   const std::vector<SignalConnection>& first_to_second) {
  ValidateLinearModel(first, "series, first model");
  ValidateLinearModel(second, "series, second model");
  const std::vector<Wire> wires = ResolveWires(first, second, first.num_inputs(), 0, first_to_second, 1.0,
                                               " of the first model", " of the second model", "series");
  LinearModel out = CloseWires(Append(first, second), wires, "series");
  out.provenance.notes = "series of [" + first.provenance.source + "] and [" + second.provenance.source + "]";
  return out;
}

LinearModel Feedback(const LinearModel& plant, const LinearModel& controller,
                     const std::vector<SignalConnection>& plant_to_controller,
                     const std::vector<SignalConnection>& controller_to_plant, double sign) {
  if (sign != 1.0 && sign != -1.0)
    throw std::invalid_argument("Feedback: sign must be +1 or -1, got " + std::to_string(sign));
  ValidateLinearModel(plant, "feedback plant");
  ValidateLinearModel(controller, "feedback controller");
  std::vector<Wire> wires = ResolveWires(plant, controller, plant.num_inputs(), 0, plant_to_controller, 1.0,
                                         " of the plant", " of the controller", "feedback");
  const std::vector<Wire> back = ResolveWires(controller, plant, 0, plant.num_outputs(), controller_to_plant,
                                              sign, " of the controller", " of the plant", "feedback");
  wires.insert(wires.end(), back.begin(), back.end());
  LinearModel out = CloseWires(Append(plant, controller), wires, "feedback");
  out.provenance.notes = std::string(sign < 0 ? "negative" : "positive") + " feedback of plant [" +
                         plant.provenance.source + "] and controller [" + controller.provenance.source + "]";
  return out;
}

LinearModel PrefixSignalNames(const LinearModel& model, const std::string& prefix) {
  LinearModel out = model;
  for (auto* list : {&out.state_names, &out.input_names, &out.output_names})
    for (auto& n : *list) n = prefix + n;
  return out;
}

}  // namespace lvlin
