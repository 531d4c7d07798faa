#include "app/case_file.h"

#include <fstream>
#include <sstream>

#include "app/case_criteria.h"
#include "lib/atomic_file.h"
#include "lib/format_number.h"
#include "lib/toml_reader.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"

namespace lvlin {
namespace {

// The case's initial.time_s, the default flight time of [analysis]
// (models/case_loader.cpp reads [initial] for the vehicle, with the same
// default).
double InitialTime(const TomlTable& root) {
  const InitialStateParams defaults;
  const std::optional<TomlTable> initial = root.OptionalTable("initial");
  return initial ? initial->Number("time_s", defaults.time) : defaults.time;
}

// Every section, each by its reader, then the vehicle (whose reader rejects
// the keys nobody looked up, and checks the [analysis] signal names against
// the plant's registry).
CaseFile LoadDocument(const TomlDocument& doc, std::filesystem::path path, std::string text,
                      const std::string& default_name) {
  CaseFile c;
  c.path = std::move(path);
  c.text = std::move(text);
  const TomlTable root = doc.root();
  if (auto cr = root.OptionalTable("criteria")) c.criteria = ReadCsiCriteria(*cr);
  c.sweep = ReadSweepRequest(root);
  c.montecarlo = ReadMonteCarloRequest(root, c.text);
  // [analysis] before the vehicle, whose reader rejects the keys nobody
  // looked up; a missing [analysis] is reported after the vehicle's own
  // errors (an empty file: "mass: missing required key" first).
  std::vector<SignalNameUse> signal_names;
  const std::optional<TomlTable> analysis = root.OptionalTable("analysis");
  if (analysis) c.analysis = ReadAnalysisRequest(*analysis, InitialTime(root), signal_names);
  c.vehicle = LoadCaseDocument(doc, default_name, signal_names);
  if (!analysis) root.Table("analysis");  // throws "analysis: missing required key"
  if (c.montecarlo && c.montecarlo->flight)
    c.montecarlo->flight_peaks =
        ResolvePeaks(*c.montecarlo->flight, LaunchVehiclePlant(c.vehicle), c.vehicle.initial.time);
  if (c.montecarlo && c.montecarlo->sweep) c.montecarlo->sweep_times_s = c.sweep->flight_times_s;
  if (c.sweep && c.sweep->flight_times_s.front() < c.vehicle.initial.time)
    throw InputError(c.sweep->where, "the first flight time (" + FormatNumber(c.sweep->flight_times_s.front()) +
                                         " s) precedes initial.time_s (" + FormatNumber(c.vehicle.initial.time) +
                                         " s): the nominal flight starts there");
  return c;
}

std::vector<double> SweepTimes(const TomlTable& s) {
  if (s.Has("flight_times_s")) {
    for (const char* k : {"start_s", "stop_s", "count"})
      if (s.Has(k)) throw s.Error(k, "give flight_times_s or start_s/stop_s/count, not both");
    std::vector<int> lines;
    std::vector<double> t = s.NumberArray("flight_times_s", NumberRule::kNonNegative, &lines);
    if (t.empty()) throw s.Error("flight_times_s", "names no flight time");
    for (std::size_t i = 1; i < t.size(); ++i)
      if (!(t[i] > t[i - 1]))
        throw InputError(s.WhereElement("flight_times_s", i),
                         "must be strictly increasing, got " + FormatNumber(t[i]) + " s after " +
                             FormatNumber(t[i - 1]) + " s");
    return t;
  }
  const double start = s.Number("start_s", NumberRule::kNonNegative);
  const double stop = s.Number("stop_s", NumberRule::kNonNegative);
  const long long count = s.Integer("count");
  if (count < 1) throw s.Error("count", "must be at least 1, got " + std::to_string(count));
  if (count > 100000) throw s.Error("count", "must be at most 100000, got " + std::to_string(count));
  if (count == 1 && stop != start) throw s.Error("count", "1 point needs stop_s = start_s");
  if (count > 1 && !(stop > start))
    throw s.Error("stop_s", "must exceed start_s (" + FormatNumber(start) + " s), got " + FormatNumber(stop) + " s");
  std::vector<double> t;
  for (long long k = 0; k < count; ++k)
    t.push_back(count == 1 ? start : start + (stop - start) * static_cast<double>(k) / static_cast<double>(count - 1));
  t.back() = stop;  // exact end point
  return t;
}

}  // namespace

std::optional<SweepRequest> ReadSweepRequest(const TomlTable& root) {
  const std::optional<TomlTable> s = root.OptionalTable("sweep");
  if (!s) return std::nullopt;
  SweepRequest r;
  r.where = s->Where();
  r.flight_times_s = SweepTimes(*s);
  r.save_models = s->Bool("save_models", false);
  return r;
}

std::optional<MonteCarloRequest> ReadMonteCarloRequest(const TomlTable& root, const std::string& case_text) {
  const std::optional<TomlTable> m = root.OptionalTable("montecarlo");
  if (!m) return std::nullopt;
  MonteCarloRequest r;
  r.where = m->Where();
  r.samples = m->Integer("samples");
  if (r.samples < 1) throw m->Error("samples", "must be at least 1, got " + std::to_string(r.samples));
  if (r.samples > 100000000) throw m->Error("samples", "must be at most 100000000, got " + std::to_string(r.samples));
  const long long seed = m->Integer("seed", 1);
  if (seed < 0) throw m->Error("seed", "must be non-negative, got " + std::to_string(seed));
  r.seed = static_cast<std::uint64_t>(seed);
  const std::string sampling = m->Choice("sampling", {"random", "latin_hypercube"}, "random");
  r.sampling = sampling == "random" ? Sampling::kIndependent : Sampling::kLatinHypercube;
  r.dispersions = ReadDispersions(*m, r.sampling, case_text);
  r.flight = ReadFlightRequest(*m);
  r.linear = m->Bool("linear", true);
  if (!r.linear && !r.flight)
    throw m->Error("linear", "false leaves nothing to compute per sample without a [montecarlo.simulation] flight");
  r.sweep = m->Bool("sweep", false);
  if (r.sweep && !root.OptionalTable("sweep"))
    throw m->Error("sweep", "true sweeps every sample over the [sweep] flight times, and the case has no [sweep] section");
  if (r.sweep && !r.linear)
    throw m->Error("sweep", "true needs the linear analysis, which linear = false turns off");
  if (r.dispersions.empty()) throw m->Error("dispersion", "no [[montecarlo.dispersion]] entry: nothing to disperse");
  return r;
}

CaseFile LoadCaseFile(const std::filesystem::path& path) {
  const TomlDocument doc = TomlDocument::Load(path);
  return LoadDocument(doc, path, ReadFileBytes(path), path.stem().string());
}

CaseFile LoadCaseText(const std::string& text, const std::string& display_name, const std::filesystem::path& base_dir,
                      const std::string& default_name) {
  const TomlDocument doc = TomlDocument::Parse(text, display_name, base_dir);
  return LoadDocument(doc, display_name, text, default_name);
}

}  // namespace lvlin
