#include "app/analysis_request.h"

#include <algorithm>
#include <optional>

#include "lib/format_number.h"
#include "lib/toml_reader.h"

namespace lvlin {
namespace {

bool IsSignalName(const std::string& s) {
  // dotted lowercase: block.quantity[.axis], e.g. piston1.cmd, nozzle.hinge_torque.x
  if (s.empty() || s.front() == '.' || s.back() == '.' || s.find("..") != std::string::npos)
    return false;
  if (s.find('.') == std::string::npos) return false;
  if (!(s[0] >= 'a' && s[0] <= 'z')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.';
  });
}

// SignalNameUse::injected_as of each kind of name.
constexpr const char* kAsInput = "an input point";
constexpr const char* kAsOpening = "a loop opening";
constexpr const char* kAsOutput = "";

std::vector<std::string> ReadSignals(const TomlTable& t, const std::string& key, const char* injected_as,
                                     std::vector<SignalNameUse>& uses,
                                     const std::vector<std::string>& fallback = {}) {
  const bool present = t.Has(key);
  std::vector<std::string> names = t.StringArray(key, fallback);
  for (size_t i = 0; i < names.size(); ++i) {
    const InputLocation at = present ? t.WhereElement(key, i) : t.Where();
    if (!IsSignalName(names[i]))
      throw InputError(at, "'" + names[i] +
                               "' is not a signal name (dotted lowercase, e.g. piston1.cmd)");
    // An input point twice would be two identical columns of B and D
    // (linearisation refuses it too; `check` should say so first).
    if (injected_as == kAsInput)
      for (size_t j = 0; j < i; ++j)
        if (names[j] == names[i]) throw InputError(at, "signal '" + names[i] + "' listed twice");
    uses.push_back({names[i], at, injected_as});
  }
  return names;
}

std::string ReadSignal(const TomlTable& t, const std::string& key, const char* injected_as,
                       std::vector<SignalNameUse>& uses) {
  const std::string name = t.String(key);
  if (!IsSignalName(name))
    throw t.Error(key, "'" + name + "' is not a signal name (dotted lowercase, e.g. piston1.cmd)");
  uses.push_back({name, t.Where(key), injected_as});
  return name;
}

}  // namespace

std::string_view ToString(ReferenceKind kind) {
  return kind == ReferenceKind::kSimulation ? "simulation" : "case";
}

AnalysisRequest ReadAnalysisRequest(const TomlTable& t, double initial_time_s, std::vector<SignalNameUse>& uses) {
  AnalysisRequest a;
  a.flight_time = t.Number("flight_time_s", initial_time_s);
  a.reference = t.Choice("reference", {"case", "simulation"}, "case") == "simulation" ? ReferenceKind::kSimulation
                                                                                    : ReferenceKind::kCase;
  a.inputs = ReadSignals(t, "inputs", kAsInput, uses);
  a.outputs = ReadSignals(t, "outputs", kAsOutput, uses);
  // Omitted: TVC closed, GNC open (the documented default); `openings = []`
  // asks for the closed vehicle.
  a.openings = ReadSignals(t, "openings", kAsOpening, uses, {"gnc.piston_cmd"});
  a.freq_min_hz = t.Number("freq_min_hz", 0.01, NumberRule::kPositive);
  a.freq_max_hz = t.Number("freq_max_hz", 1000.0, NumberRule::kPositive);
  if (!(a.freq_max_hz > a.freq_min_hz))
    throw t.Error("freq_max_hz", "must exceed freq_min_hz (" + FormatNumber(a.freq_min_hz, 6) + "), got " +
                                     FormatNumber(a.freq_max_hz, 6));
  const long long n = t.Integer("freq_points", 400);
  if (n < 2 || n > 1000000) throw t.Error("freq_points", "must be in [2, 1000000], got " + std::to_string(n));
  a.freq_points = static_cast<int>(n);
  a.slow_pole_limit_hz = t.Number("slow_pole_limit_hz", 2e-3, NumberRule::kNonNegative);
  // The method's names as analysis/frequency_response.h spells them, in the
  // order of the message ("must be one of auto, dense, sparse, bordered").
  std::vector<std::string> methods;
  for (FrequencyResponseMethod m : {FrequencyResponseMethod::kAuto, FrequencyResponseMethod::kHessenberg,
                                    FrequencyResponseMethod::kSparse, FrequencyResponseMethod::kBordered})
    methods.emplace_back(ToString(m));
  a.frequency_response_method =
      ParseFrequencyResponseMethod(t.Choice("frequency_response_method", methods, methods.front()));
  // The disk of the disk margins (analysis/disk_margins.h): 0 balanced, +1
  // S-based, -1 T-based.
  a.disk_margin_skew = t.Number("disk_margin_skew", 0.0);
  if (!(a.disk_margin_skew >= -1.0 && a.disk_margin_skew <= 1.0))
    throw t.Error("disk_margin_skew", "must be in [-1, 1], got " + FormatNumber(a.disk_margin_skew, 6));
  if (const std::optional<TomlTable> cl = t.OptionalTable("closed_loop")) {
    a.closed_loop_inputs = ReadSignals(*cl, "inputs", kAsInput, uses);
    a.closed_loop_outputs = ReadSignals(*cl, "outputs", kAsOutput, uses);
  }
  for (const TomlTable& b : t.TableArray("bode"))
    a.bode.push_back({ReadSignal(b, "input", kAsInput, uses), ReadSignal(b, "output", kAsOutput, uses)});
  for (const TomlTable& l : t.TableArray("loop")) {
    LoopSpec loop;
    loop.name = l.String("name");
    loop.input = ReadSignal(l, "input", kAsInput, uses);
    loop.output = ReadSignal(l, "output", kAsOutput, uses);
    loop.openings = ReadSignals(l, "openings", kAsOpening, uses, {});
    loop.sign = l.Number("sign", -1.0);
    if (loop.sign != 1.0 && loop.sign != -1.0)
      throw l.Error("sign", "must be +1 or -1, got " + FormatNumber(loop.sign, 6));
    a.loops.push_back(std::move(loop));
  }
  return a;
}

}  // namespace lvlin
