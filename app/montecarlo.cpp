#include "app/montecarlo.h"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <type_traits>
#include <variant>

#include <nlohmann/json.hpp>

#include "app/campaign_plots.h"
#include "app/parallel_for.h"
#include "app/progress.h"
#include "app/sample_flight.h"
#include "app/sweep.h"
#include "lib/atomic_file.h"
#include "lib/format_number.h"
#include "lib/output_dir.h"
#include "lib/statistics.h"
#include "lib/version.h"
#include "models/launch_vehicle_plant.h"

namespace lvlin {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

// FNV-1a, 64 bit (Fowler, Noll, Vo): the campaign's fingerprint of the case.
std::string Fnv1a64Hex(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

double ParseExact(const Json& j) {
  const std::string s = j.get<std::string>();
  if (s == "inf") return std::numeric_limits<double>::infinity();
  if (s == "-inf") return -std::numeric_limits<double>::infinity();
  if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) throw std::runtime_error("not a number: '" + s + "'");
  return v;
}

std::string SampleFileName(std::int64_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%09lld.json", static_cast<long long>(i));
  return buf;
}

// ---- Sample records as JSON (every double as its exact text) ----------------

// The numbers of a loop verdict in its sample record, in the record's order
// (between "closed_loop_stable" and "violations").
struct VerdictNumber {
  const char* key;
  double LoopVerdict::*field;
};
const VerdictNumber kVerdictNumbers[] = {
    {"phase_margin_deg", &LoopVerdict::phase_margin_deg},
    {"phase_margin_freq_hz", &LoopVerdict::phase_margin_freq_hz},
    {"delay_margin_s", &LoopVerdict::delay_margin_s},
    {"gain_margin_hf_db", &LoopVerdict::gain_margin_hf_db},
    {"gain_margin_hf_freq_hz", &LoopVerdict::gain_margin_hf_freq_hz},
    {"gain_margin_lf_db", &LoopVerdict::gain_margin_lf_db},
    {"gain_margin_lf_freq_hz", &LoopVerdict::gain_margin_lf_freq_hz},
    {"disk_alpha", &LoopVerdict::disk_alpha},
    {"disk_gain_margin_low_db", &LoopVerdict::disk_gain_margin_low_db},
    {"disk_gain_margin_high_db", &LoopVerdict::disk_gain_margin_high_db},
    {"disk_phase_margin_deg", &LoopVerdict::disk_phase_margin_deg},
    {"disk_freq_hz", &LoopVerdict::disk_freq_hz},
};

Json VerdictJson(const LoopVerdict& v) {
  Json j = {{"loop", v.loop}, {"closed_loop_stable", v.closed_loop_stable}};
  for (const VerdictNumber& n : kVerdictNumbers) j[n.key] = ExactNumber(v.*n.field);
  j["violations"] = v.violations;
  j["pass"] = v.pass;
  return j;
}

LoopVerdict VerdictFromJson(const Json& l) {
  LoopVerdict v;
  v.loop = l.at("loop").get<std::string>();
  v.closed_loop_stable = l.at("closed_loop_stable").get<bool>();
  for (const VerdictNumber& n : kVerdictNumbers) v.*n.field = ParseExact(l.at(n.key));
  v.violations = l.at("violations").get<int>();
  v.pass = l.at("pass").get<bool>();
  return v;
}

Json RecordJson(const SampleRecord& r) {
  Json j;
  j["sample"] = r.sample;
  j["status"] = r.status;
  j["message"] = r.message;
  Json values = Json::array();
  for (double v : r.values) values.push_back(ExactNumber(v));
  j["values"] = values;
  Json loops = Json::array();
  for (const LoopVerdict& v : r.verdicts) loops.push_back(VerdictJson(v));
  j["loops"] = loops;
  if (!r.flight_status.empty()) {
    Json peaks = Json::array();
    for (double v : r.flight_peaks) peaks.push_back(ExactNumber(v));
    j["flight"] = {{"status", r.flight_status}, {"message", r.flight_message}, {"peaks", peaks}, {"pass", r.flight_pass}};
  }
  if (!r.sweep_status.empty()) {
    Json points = Json::array();
    for (const SampleSweepPoint& p : r.sweep) {
      Json pl = Json::array();
      for (const LoopVerdict& v : p.verdicts) pl.push_back(VerdictJson(v));
      points.push_back({{"flight_time_s", ExactNumber(p.flight_time_s)}, {"status", p.status}, {"loops", pl}});
    }
    j["sweep"] = {{"status", r.sweep_status}, {"message", r.sweep_message}, {"points", points}, {"pass", r.sweep_pass}};
  }
  j["pass"] = r.pass;
  return j;
}

SampleRecord RecordFromJson(const Json& j) {
  SampleRecord r;
  r.sample = j.at("sample").get<std::int64_t>();
  r.status = j.at("status").get<std::string>();
  r.message = j.at("message").get<std::string>();
  for (const Json& v : j.at("values")) r.values.push_back(ParseExact(v));
  for (const Json& l : j.at("loops")) r.verdicts.push_back(VerdictFromJson(l));
  if (j.contains("flight")) {
    const Json& f = j.at("flight");
    r.flight_status = f.at("status").get<std::string>();
    r.flight_message = f.at("message").get<std::string>();
    for (const Json& v : f.at("peaks")) r.flight_peaks.push_back(ParseExact(v));
    r.flight_pass = f.at("pass").get<bool>();
  }
  if (j.contains("sweep")) {
    const Json& w = j.at("sweep");
    r.sweep_status = w.at("status").get<std::string>();
    r.sweep_message = w.at("message").get<std::string>();
    for (const Json& p : w.at("points")) {
      SampleSweepPoint sp;
      sp.flight_time_s = ParseExact(p.at("flight_time_s"));
      sp.status = p.at("status").get<std::string>();
      for (const Json& l : p.at("loops")) sp.verdicts.push_back(VerdictFromJson(l));
      r.sweep.push_back(std::move(sp));
    }
    r.sweep_pass = w.at("pass").get<bool>();
  }
  r.pass = j.at("pass").get<bool>();
  return r;
}


// ---- The campaign folder --------------------------------------------------------

// A new folder, or the same campaign's folder to resume; never another's.
void PrepareCampaignFolder(const fs::path& dir, const CampaignIdentity& id, const std::vector<fs::path>& inputs) {
  CheckReplaceableOutputDir(dir, inputs);
  const InputLocation where{dir.string(), std::nullopt, {}};
  const fs::path idfile = dir / "campaign.json";
  std::error_code ec;
  if (fs::exists(idfile, ec)) {
    const CampaignIdentity found = CampaignIdentity::FromJson(ReadFileBytes(idfile), idfile.string());
    if (!(found == id)) {
      std::string what = found.case_hash != id.case_hash   ? "case file"
                         : found.seed != id.seed           ? "seed (" + std::to_string(found.seed) + " there, " + std::to_string(id.seed) + " here)"
                         : found.samples != id.samples     ? "sample count (" + std::to_string(found.samples) + " there, " + std::to_string(id.samples) + " here)"
                                                           : "dispersions or sampling";
      throw InputError(where, "holds another campaign (its " + what +
                                  " differs); choose another --out, or remove the folder to start again");
    }
  } else if (fs::exists(dir, ec) && !fs::is_empty(dir, ec)) {
    throw InputError(where, "is an lvlin output folder but not a campaign (no campaign.json); choose another --out");
  }
  fs::create_directories(dir / "samples");
  WriteOutputMarker(dir);
  if (!fs::exists(idfile, ec)) WriteFileAtomically(idfile, id.Json());
}

// ---- Tables and summary ---------------------------------------------------------

const std::vector<std::string>& LoopColumns() {
  static const std::vector<std::string> c = {"closed_loop_stable", "phase_margin_deg", "delay_margin_s",
                                             "gain_margin_hf_db", "gain_margin_lf_db", "disk_gain_margin_high_db",
                                             "disk_phase_margin_deg", "violations", "verdict"};
  return c;
}

std::vector<std::string> ValueColumns(const CampaignIdentity& id) {
  std::vector<std::string> cols;
  for (const std::string& d : id.dispersions) {
    std::string key = d.substr(0, d.find(' '));
    const std::string apply = d.substr(d.find(' ') + 1, d.find(' ', d.find(' ') + 1) - d.find(' ') - 1);
    if (apply != "set") key += "." + apply;
    while (std::find(cols.begin(), cols.end(), key) != cols.end()) key += "'";
    cols.push_back(key);
  }
  return cols;
}

// One outcome column's statistics into `outcomes` and a row of `md`. Margins
// (`margin`) count an infinite value as "no crossing" and print to 3
// decimals; flight peaks print to 4 significant digits.
void AddOutcome(const std::string& col, std::vector<double> v, bool margin, const std::vector<std::uint64_t>& index,
                Json& outcomes, std::string& md) {
  static const std::vector<double> percents = {1, 5, 50, 95, 99};
  std::size_t none = 0;
  if (margin)
    for (double& x : v)
      if (std::isinf(x)) {
        x = std::numeric_limits<double>::quiet_NaN();
        ++none;
      }
  std::size_t finite = 0;
  for (double x : v) finite += std::isfinite(x) ? 1 : 0;
  const std::string none_text = margin ? std::to_string(none) : std::string();
  if (finite == 0) {
    outcomes[col] = margin ? Json{{"count", 0}, {"no_crossing", none}} : Json{{"count", 0}};
    md += "| " + col + " | 0 | " + none_text + (none_text.empty() ? "| " : " | ") +
          (margin ? "no crossing in any sample" : "no flight finished") + " | | | | | | |\n";
    return;
  }
  const SummaryStatistics s = Summarize(v, percents, index);
  auto num = [](double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
  Json pj = Json::object();
  for (std::size_t k = 0; k < percents.size(); ++k) pj["p" + FormatNumber(percents[k])] = num(s.percentiles[k]);
  Json o = {{"count", s.count}};
  if (margin) o["no_crossing"] = none;
  o.update({{"mean", num(s.mean)}, {"std", num(s.std_dev)}, {"min", num(s.min)}, {"min_sample", s.min_sample},
            {"max", num(s.max)}, {"max_sample", s.max_sample}, {"percentiles", pj}});
  outcomes[col] = o;
  auto f = [margin](double x) {
    if (!std::isfinite(x)) return std::string("-");
    return margin ? FormatNumber(std::round(x * 1000) / 1000) : FormatNumber(x, 4);
  };
  md += "| " + col + " | " + std::to_string(s.count) + " | " + none_text + (none_text.empty() ? "| " : " | ") +
        f(s.mean) + " | " + f(s.std_dev) +
        " | " + f(s.min) + " (" + std::to_string(s.min_sample) + ") | " + f(s.percentiles[1]) + " | " +
        f(s.percentiles[2]) + " | " + f(s.percentiles[3]) + " | " + f(s.max) + " (" + std::to_string(s.max_sample) +
        ") |\n";
}

Json SummaryJson(const CampaignIdentity& id, const CampaignTable& t, const std::vector<SampleRecord>& records,
                 std::string& md) {
  std::vector<std::uint64_t> index;
  for (const SampleRecord& r : records) index.push_back(static_cast<std::uint64_t>(r.sample));
  Json outcomes = Json::object();
  md += "| outcome | n | none | mean | std | min (sample) | p5 | p50 | p95 | max (sample) |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& loop : id.loops)
    for (const char* q : {"phase_margin_deg", "delay_margin_s", "gain_margin_hf_db", "gain_margin_lf_db",
                          "disk_gain_margin_high_db", "disk_phase_margin_deg"})
      AddOutcome(loop + "." + q, t.Numbers(loop + "." + q), true, index, outcomes, md);
  for (const std::string& p : id.peaks)
    AddOutcome("flight.peak." + p, t.Numbers("flight.peak." + p), false, index, outcomes, md);
  std::uint64_t failures = 0, errors = 0, flight_failures = 0, diverged = 0;
  std::map<std::string, std::uint64_t> loop_failures;
  for (const SampleRecord& r : records) {
    flight_failures += !r.flight_status.empty() && !r.flight_pass ? 1 : 0;
    diverged += r.flight_status == "diverged" ? 1 : 0;
    failures += r.pass ? 0 : 1;
    errors += r.status == "ok" ? 0 : 1;
    for (const LoopVerdict& v : r.verdicts) loop_failures[v.loop] += v.pass ? 0 : 1;
  }
  const FailureProbability p = EstimateFailureProbability(failures, records.size(), 0.95);
  Json fp = {{"failures", p.failures}, {"samples", p.samples}, {"estimate", p.estimate},
             {"lower", p.lower}, {"upper", p.upper}, {"confidence", p.confidence},
             {"method", "Clopper-Pearson (exact binomial)"}};
  md += "\nFailure probability (a sample fails when its run fails, any loop verdict is a fail or its flight "
        "fails): " +
        std::to_string(failures) + " of " + std::to_string(records.size()) + " = " + FormatNumber(p.estimate) +
        ", 95 % Clopper-Pearson interval [" + FormatNumber(p.lower) + ", " + FormatNumber(p.upper) + "]; " +
        std::to_string(errors) + " sample(s) did not complete.\n";
  if (!id.flight.empty()) {
    const FailureProbability fl = EstimateFailureProbability(flight_failures, records.size(), 0.95);
    fp["flight"] = {{"failures", fl.failures}, {"diverged", diverged}, {"estimate", fl.estimate},
                    {"lower", fl.lower}, {"upper", fl.upper}};
    md += "\nFlight (" + id.flight + "): " + std::to_string(flight_failures) + " of " +
          std::to_string(records.size()) + " samples fail (" + std::to_string(diverged) +
          " diverged, the others exceed a limit), " + FormatNumber(fl.estimate) + ", 95 % interval [" +
          FormatNumber(fl.lower) + ", " + FormatNumber(fl.upper) + "].\n";
  }
  Json per_loop = Json::object();
  md += "\n| loop | failing samples | estimate | 95 % interval |\n|---|---|---|---|\n";
  for (const std::string& loop : id.loops) {
    const FailureProbability lp = EstimateFailureProbability(loop_failures[loop], records.size(), 0.95);
    per_loop[loop] = {{"failures", lp.failures}, {"estimate", lp.estimate}, {"lower", lp.lower}, {"upper", lp.upper}};
    md += "| " + loop + " | " + std::to_string(lp.failures) + " | " + FormatNumber(lp.estimate) + " | [" +
          FormatNumber(lp.lower) + ", " + FormatNumber(lp.upper) + "] |\n";
  }
  return {{"campaign", Json::parse(id.Json())},
          {"samples", records.size()},
          {"incomplete_samples", errors},
          {"failure_probability", fp},
          {"loop_failure_probability", per_loop},
          {"outcomes", outcomes},
          {"statistics", "mean, sample standard deviation (n - 1), percentiles by linear interpolation between "
                         "order statistics (numpy's default), over the samples with a crossing"}};
}

// Per loop, the smallest of each binding margin over every flight time and
// sample, with where it is (summary.json "envelope", a table in summary.md).
Json EnvelopeSummary(const CampaignIdentity& id, const CampaignTable& envelope, std::string& md) {
  Json out = Json::object();
  const std::size_t sample_times = id.sweep_times_s.size() * static_cast<std::size_t>(id.samples);
  md += "## Margin envelope over flight time\n\nEach sample swept over " + std::to_string(id.sweep_times_s.size()) +
        " flight times on its own flight (envelope.csv: minimum, median and maximum at each time). The smallest "
        "margin over every time and sample, where it is, and the sample-times whose verdict fails (of " +
        std::to_string(sample_times) + "):\n\n"
        "| loop | phase margin (deg) | gain margin, increase (dB) | gain margin, reduction (dB) | disk phase margin "
        "(deg) | failing |\n|---|---|---|---|---|---|\n";
  const std::size_t c_time = envelope.Column("flight_time_s"), c_loop = envelope.Column("loop"),
                    c_fail = envelope.Column("failures");
  for (const std::string& loop : id.loops) {
    Json l = Json::object();
    double failing = 0.0;
    for (const auto& row : envelope.rows)
      if (std::get<std::string>(row[c_loop]) == loop) failing += std::get<double>(row[c_fail]);
    l["failing_sample_times"] = failing;
    md += "| " + loop + " |";
    for (const char* metric : {"phase_margin_deg", "gain_margin_hf_db", "gain_margin_lf_db", "disk_phase_margin_deg"}) {
      const std::size_t c_min = envelope.Column(std::string(metric) + ".min"),
                        c_sample = envelope.Column(std::string(metric) + ".min_sample");
      double best = std::numeric_limits<double>::infinity(), t = 0.0, sample = -1.0;
      for (const auto& row : envelope.rows) {
        if (std::get<std::string>(row[c_loop]) != loop) continue;
        const double* v = std::get_if<double>(&row[c_min]);
        if (v && *v < best) {
          best = *v;
          t = std::get<double>(row[c_time]);
          sample = std::get<double>(row[c_sample]);
        }
      }
      if (!std::isfinite(best)) {
        l[metric] = nullptr;
        md += " no crossing |";
        continue;
      }
      l[metric] = {{"min", ExactNumber(best)}, {"flight_time_s", ExactNumber(t)}, {"sample", sample}};
      md += " " + FormatNumber(best, 4) + " at " + FormatNumber(t) + " s (sample " + FormatNumber(sample) + ") |";
    }
    md += " " + FormatNumber(failing) + " |\n";
    out[loop] = l;
  }
  md += "\n";
  return out;
}

std::vector<std::string> WriteCampaignTables(const fs::path& dir, const CampaignIdentity& id,
                                             const std::vector<SampleRecord>& records, bool plots) {
  const CampaignTable t = SamplesTable(id, records);
  t.Write(dir, "samples");
  std::string md = "# lvlin montecarlo: " + id.case_name + "\n\n" + std::to_string(id.samples) + " samples, seed " +
                   std::to_string(id.seed) + ", " + id.sampling + " sampling; dispersions:\n\n";
  for (const std::string& d : id.dispersions) md += "- " + d + "\n";
  md += "\n";
  Json summary = SummaryJson(id, t, records, md);
  std::optional<CampaignTable> envelope;
  if (!id.sweep_times_s.empty()) {
    envelope = EnvelopeTable(id, records);
    envelope->Write(dir, "envelope");
    summary["envelope"] = EnvelopeSummary(id, *envelope, md);
  }
  WriteFileAtomically(dir / "summary.json", summary.dump(1) + "\n");
  WriteFileAtomically(dir / "summary.md", md);
  std::vector<std::string> warnings;
  if (!plots) return warnings;
  PlotResult pr;
  if (envelope)
    pr.Append(PlotEnvelope(*envelope, id.loops,
                           {id.criterion_phase_margin_deg, id.criterion_gain_margin_hf_db, id.criterion_gain_margin_lf_db},
                           id.case_name, dir));
  const std::vector<std::string> vc = ValueColumns(id);
  if (vc.size() >= 2)
    pr.Append(PlotSampleScatter(t, vc[0], vc[1], id.case_name + ": dispersed samples, failures starred",
                                dir / "scatter", {}));
  for (const std::string& loop : id.loops)
    if (loop.rfind("gnc.", 0) == 0)
      pr.Append(PlotHistogram(t, loop + ".phase_margin_deg", id.case_name + ": " + loop + " binding phase margin (deg)",
                              dir / ("histogram_" + loop + "_phase_margin"), {}));
  // The flight's structural load indicator and every stroke.
  for (const std::string& p : id.peaks) {
    const bool stroke = p.size() > 4 && p.compare(p.size() - 4, 4, ".pos") == 0 && p.find("piston") != std::string::npos;
    if (p != "q_alpha" && !stroke) continue;
    const std::string what = p == "q_alpha" ? "peak q-alpha (Pa rad)" : "peak |" + p + "| (m)";
    std::string file = "histogram_flight_" + p;
    std::replace(file.begin(), file.end(), '.', '_');
    pr.Append(PlotHistogram(t, "flight.peak." + p, id.case_name + ": flight " + what, dir / file, {}));
  }
  return pr.warnings;
}

}  // namespace

std::map<std::int64_t, SampleRecord> LoadSampleRecords(const fs::path& dir) {
  std::map<std::int64_t, SampleRecord> out;
  const fs::path samples = dir / "samples";
  std::error_code ec;
  if (!fs::is_directory(samples, ec)) return out;
  for (const auto& e : fs::directory_iterator(samples)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.' || e.path().extension() != ".json") continue;
    try {
      SampleRecord r = RecordFromJson(Json::parse(ReadFileBytes(e.path())));
      if (e.path().filename() == SampleFileName(r.sample)) out[r.sample] = std::move(r);
    } catch (const std::exception&) {
    }
  }
  return out;
}

ShardSpec ParseShard(const std::string& text) {
  const InputLocation where{"", std::nullopt, "--shard"};
  const std::size_t slash = text.find('/');
  long long k = 0, n = 0;
  const auto ok = [&](const std::string& s, long long& v) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
  };
  if (slash == std::string::npos || !ok(text.substr(0, slash), k) || !ok(text.substr(slash + 1), n) || n < 1 ||
      k < 1 || k > n)
    throw InputError(where, "must be K/N with 1 <= K <= N (e.g. 3/16), got '" + text + "'");
  return {k, n};
}

std::string CampaignIdentity::Json() const {
  lvlin::Json j;
  j["lvlin_version"] = kVersion;
  j["case"] = case_name;
  j["case_fnv1a64"] = case_hash;
  j["seed"] = seed;
  j["samples"] = samples;
  j["sampling"] = sampling;
  j["dispersions"] = dispersions;
  j["loops"] = loops;
  if (!flight.empty()) {
    j["flight"] = flight;
    j["peaks"] = peaks;
  }
  if (!sweep_times_s.empty()) {
    lvlin::Json times = lvlin::Json::array();
    for (double t : sweep_times_s) times.push_back(ExactNumber(t));
    j["sweep_times_s"] = times;
    j["envelope_criteria"] = {{"phase_margin_deg", ExactNumber(criterion_phase_margin_deg)},
                              {"gain_margin_hf_db", ExactNumber(criterion_gain_margin_hf_db)},
                              {"gain_margin_lf_db", ExactNumber(criterion_gain_margin_lf_db)}};
  }
  return j.dump(1) + "\n";
}

CampaignIdentity CampaignIdentity::FromJson(const std::string& text, const std::string& file) {
  try {
    const lvlin::Json j = lvlin::Json::parse(text);
    CampaignIdentity id;
    id.case_name = j.at("case").get<std::string>();
    id.case_hash = j.at("case_fnv1a64").get<std::string>();
    id.seed = j.at("seed").get<std::uint64_t>();
    id.samples = j.at("samples").get<std::int64_t>();
    id.sampling = j.at("sampling").get<std::string>();
    id.dispersions = j.at("dispersions").get<std::vector<std::string>>();
    id.loops = j.at("loops").get<std::vector<std::string>>();
    id.flight = j.value("flight", std::string());
    id.peaks = j.value("peaks", std::vector<std::string>());
    if (j.contains("sweep_times_s"))
      for (const lvlin::Json& t : j.at("sweep_times_s")) id.sweep_times_s.push_back(ParseExact(t));
    if (j.contains("envelope_criteria")) {
      const lvlin::Json& c = j.at("envelope_criteria");
      id.criterion_phase_margin_deg = ParseExact(c.at("phase_margin_deg"));
      id.criterion_gain_margin_hf_db = ParseExact(c.at("gain_margin_hf_db"));
      id.criterion_gain_margin_lf_db = ParseExact(c.at("gain_margin_lf_db"));
    }
    return id;
  } catch (const std::exception& e) {
    throw InputError({file, std::nullopt, {}}, std::string("is not a campaign description: ") + e.what());
  }
}

CampaignIdentity IdentityOf(const CaseFile& c, const MonteCarloRequest& r) {
  CampaignIdentity id;
  id.case_name = c.vehicle.name.empty() ? c.path.stem().string() : c.vehicle.name;
  id.case_hash = Fnv1a64Hex(c.text);
  id.seed = r.seed;
  id.samples = r.samples;
  id.sampling = r.sampling == Sampling::kIndependent ? "random" : "latin_hypercube";
  for (const DispersionSpec& d : r.dispersions) {
    const char* kinds[] = {"uniform", "gaussian", "grid", "circle"};
    id.dispersions.push_back(d.key + " " + DispersionApplyName(d.apply) + " " + kinds[d.distribution.index()]);
  }
  if (r.linear)
    for (const LoopSpec& l : LoopSpecs(c.vehicle, c.analysis)) id.loops.push_back(l.name);
  if (r.flight) {
    id.flight = DescribeFlight(*r.flight);
    id.peaks = r.flight_peaks;
  }
  if (r.sweep) {
    id.sweep_times_s = r.sweep_times_s;
    id.criterion_phase_margin_deg = c.criteria.rigid_phase_margin_deg;
    id.criterion_gain_margin_hf_db = c.criteria.rigid_gain_margin_db;
    id.criterion_gain_margin_lf_db = c.criteria.aero_gain_margin_db;
  }
  return id;
}

MonteCarloRequest EffectiveRequest(const CaseFile& c, const MonteCarloOptions& o) {
  if (!c.montecarlo)
    throw InputError({c.path.string(), std::nullopt, "montecarlo"},
                     "the case has no [montecarlo] section (samples, seed, [[montecarlo.dispersion]])");
  MonteCarloRequest r = *c.montecarlo;
  if (o.seed) r.seed = *o.seed;
  if (o.samples) {
    if (*o.samples < 1) throw InputError({"", std::nullopt, "--samples"}, "must be at least 1, got " + std::to_string(*o.samples));
    r.samples = *o.samples;
  }
  if (o.only_sample && (*o.only_sample < 0 || *o.only_sample >= r.samples))
    throw InputError({"", std::nullopt, "--sample"}, "must be in 0.." + std::to_string(r.samples - 1) + ", got " +
                                                         std::to_string(*o.only_sample));
  return r;
}

namespace {

std::string DispersedText(const CaseFile& c, const MonteCarloRequest& r, const std::vector<double>& values) {
  return DispersedCaseText(c.text, c.path.string(), c.path.parent_path(), r.dispersions, values);
}

// Each dispersion applied alone at its neutral value (offset 0, scale 1, set
// to the mean or the range's middle) must give a case the loader accepts:
// a key the schema does not know is bad input of the campaign, reported at
// the dispersion's entry, not a failure of every sample.
void ValidateDispersions(const CaseFile& c, const MonteCarloRequest& r) {
  for (std::size_t k = 0; k < r.dispersions.size(); ++k) {
    const DispersionSpec& d = r.dispersions[k];
    double neutral = d.apply == DispersionApply::kScale ? 1.0 : 0.0;
    if (d.apply == DispersionApply::kSet)
      neutral = std::visit(
          [](const auto& dist) -> double {
            using T = std::decay_t<decltype(dist)>;
            if constexpr (std::is_same_v<T, Gaussian>) return dist.mean;
            else if constexpr (std::is_same_v<T, CircleGrid>) return 0.0;
            else return 0.5 * (dist.min + dist.max);
          },
          d.distribution);
    const std::string text = DispersedCaseText(c.text, c.path.string(), c.path.parent_path(), {d}, {neutral});
    try {
      LoadCaseText(text, c.path.string(), c.path.parent_path(), c.vehicle.name);
    } catch (const InputError& e) {
      const std::string key = CaseKeyOf(d);  // d.key, or the [modes.adjust.<mode>] table it writes
      if (e.problem().find("unknown key") != std::string::npos || e.where().key == key ||
          e.where().key.rfind(key + ".", 0) == 0)
        throw InputError(d.where, "'" + d.key + "' is not a key the case accepts: " + e.problem());
    }
  }
}

}  // namespace

SampleRecord RunSample(const CaseFile& c, const MonteCarloRequest& r, std::int64_t sample, const RunCaseOptions& run) {
  SampleRecord rec;
  rec.sample = sample;
  rec.values = DrawSample(r.dispersions, r.seed, static_cast<std::uint64_t>(sample), static_cast<std::uint64_t>(r.samples));
  std::optional<CaseFile> sc;
  try {
    const std::string name = c.path.string() + " (sample " + std::to_string(sample) + ")";
    sc = LoadCaseText(DispersedText(c, r, rec.values), name, c.path.parent_path(), c.vehicle.name);
    rec.pass = true;
    if (r.linear) {
      RunCaseOptions o = run;
      o.criteria = c.criteria;
      o.simultaneous_disk_margins = false;  // the records hold the loops' own verdicts
      o.report_curves = false;
      rec.verdicts = LoopVerdicts(RunCase(sc->vehicle, sc->analysis, o));
      rec.pass = AllPass(rec.verdicts);
    }
  } catch (const std::exception& e) {
    rec.status = "failed";
    rec.message = e.what();
    rec.verdicts.clear();
    rec.pass = false;
  }
  // The flight, for every sample whose case loads (a failed trim does not
  // stop the vehicle from flying).
  if (r.flight && sc) {
    try {
      const FlightOutcome f = FlySample(LaunchVehiclePlant(sc->vehicle), *r.flight, r.flight_peaks);
      rec.flight_status = f.status;
      rec.flight_message = f.message;
      rec.flight_peaks = f.peaks;
      rec.flight_pass = f.pass;
    } catch (const std::exception& e) {
      rec.flight_status = "failed";
      rec.flight_message = e.what();
      rec.flight_peaks.assign(r.flight_peaks.size(), std::numeric_limits<double>::quiet_NaN());
      rec.flight_pass = false;
    }
    rec.pass = rec.pass && rec.flight_pass;
  }
  // The sweep, on the sample's own flight through the sweep times.
  if (r.sweep && sc) {
    try {
      SweepOptions so;
      so.run = run;
      so.run.criteria = c.criteria;
      so.jobs = 1;
      so.plots = false;
      const SweepResult sweep = RunSweep(*sc, so);
      rec.sweep_status = "ok";
      for (const SweepPoint& p : sweep.points) rec.sweep.push_back({p.flight_time_s, p.status, p.verdicts});
      rec.sweep_pass = sweep.all_pass;
    } catch (const std::exception& e) {
      rec.sweep_status = "failed";
      rec.sweep_message = e.what();
      rec.sweep.clear();
      rec.sweep_pass = false;
    }
    rec.pass = rec.pass && rec.sweep_pass;
  }
  return rec;
}

CampaignTable SamplesTable(const CampaignIdentity& id, const std::vector<SampleRecord>& records) {
  CampaignTable t;
  t.columns = {"sample", "status", "message"};
  const std::vector<std::string> vc = ValueColumns(id);
  t.columns.insert(t.columns.end(), vc.begin(), vc.end());
  for (const std::string& loop : id.loops)
    for (const std::string& q : LoopColumns()) t.columns.push_back(loop + "." + q);
  if (!id.flight.empty()) {
    t.columns.push_back("flight.status");
    for (const std::string& p : id.peaks) t.columns.push_back("flight.peak." + p);
    t.columns.push_back("flight.verdict");
    t.columns.push_back("flight.message");
  }
  if (!id.sweep_times_s.empty()) {
    t.columns.push_back("sweep.status");
    t.columns.push_back("sweep.failed_times");
    t.columns.push_back("sweep.verdict");
    t.columns.push_back("sweep.message");
  }
  t.columns.push_back("verdict");
  // Cells built in place (g++ 12 sees a variant temporary as maybe uninitialised).
  for (const SampleRecord& r : records) {
    std::vector<TableCell> row;
    auto num = [&row](double v) { row.emplace_back(std::in_place_type<double>, v); };
    auto text = [&row](const std::string& v) { row.emplace_back(std::in_place_type<std::string>, v); };
    num(static_cast<double>(r.sample));
    text(r.status);
    text(r.message);
    for (double v : r.values) num(v);
    for (const std::string& loop : id.loops) {
      const auto it = std::find_if(r.verdicts.begin(), r.verdicts.end(), [&](const LoopVerdict& v) { return v.loop == loop; });
      if (it == r.verdicts.end()) {
        for (std::size_t k = 0; k < LoopColumns().size(); ++k) row.emplace_back(std::in_place_type<std::monostate>);
        continue;
      }
      text(it->closed_loop_stable ? "yes" : "no");
      num(it->phase_margin_deg);
      num(it->delay_margin_s);
      num(it->gain_margin_hf_db);
      num(it->gain_margin_lf_db);
      num(it->disk_gain_margin_high_db);
      num(it->disk_phase_margin_deg);
      num(static_cast<double>(it->violations));
      text(it->pass ? "pass" : "fail");
    }
    if (!id.flight.empty()) {
      text(r.flight_status);
      for (std::size_t k = 0; k < id.peaks.size(); ++k) {
        if (k < r.flight_peaks.size() && !std::isnan(r.flight_peaks[k])) num(r.flight_peaks[k]);
        else row.emplace_back(std::in_place_type<std::monostate>);
      }
      text(r.flight_status.empty() ? "" : r.flight_pass ? "pass" : "fail");
      text(r.flight_message);
    }
    if (!id.sweep_times_s.empty()) {
      text(r.sweep_status);
      if (r.sweep_status == "ok") {
        std::size_t failed = 0;
        for (const SampleSweepPoint& p : r.sweep) failed += p.status == "ok" && AllPass(p.verdicts) ? 0 : 1;
        num(static_cast<double>(failed));
      } else {
        row.emplace_back(std::in_place_type<std::monostate>);
      }
      text(r.sweep_status.empty() ? "" : r.sweep_pass ? "pass" : "fail");
      text(r.sweep_message);
    }
    text(r.pass ? "pass" : "fail");
    t.AddRow(std::move(row));
  }
  return t;
}

namespace {

// The margins of the envelope, as LoopVerdict holds them.
struct EnvelopeMetric {
  const char* name;
  double LoopVerdict::*value;
};
const EnvelopeMetric kEnvelopeMetrics[] = {
    {"phase_margin_deg", &LoopVerdict::phase_margin_deg},
    {"delay_margin_s", &LoopVerdict::delay_margin_s},
    {"gain_margin_hf_db", &LoopVerdict::gain_margin_hf_db},
    {"gain_margin_lf_db", &LoopVerdict::gain_margin_lf_db},
    {"disk_gain_margin_high_db", &LoopVerdict::disk_gain_margin_high_db},
    {"disk_phase_margin_deg", &LoopVerdict::disk_phase_margin_deg},
};

}  // namespace

CampaignTable EnvelopeTable(const CampaignIdentity& id, const std::vector<SampleRecord>& records) {
  CampaignTable t;
  t.columns = {"flight_time_s", "loop", "samples", "failures"};
  for (const EnvelopeMetric& m : kEnvelopeMetrics)
    for (const char* q : {".min", ".min_sample", ".median", ".max"}) t.columns.push_back(std::string(m.name) + q);
  const std::size_t n_times = id.sweep_times_s.size();
  for (std::size_t k = 0; k < n_times; ++k) {
    for (const std::string& loop : id.loops) {
      std::vector<std::pair<const LoopVerdict*, std::int64_t>> found;
      std::int64_t failures = 0;
      for (const SampleRecord& r : records) {
        const LoopVerdict* v = nullptr;
        if (r.sweep_status == "ok" && r.sweep.size() == n_times && r.sweep[k].status == "ok")
          for (const LoopVerdict& x : r.sweep[k].verdicts)
            if (x.loop == loop) v = &x;
        if (v) found.emplace_back(v, r.sample);
        if (!v || !v->pass) ++failures;
      }
      std::vector<TableCell> row;
      auto num = [&row](double x) { row.emplace_back(std::in_place_type<double>, x); };
      num(id.sweep_times_s[k]);
      row.emplace_back(std::in_place_type<std::string>, loop);
      num(static_cast<double>(found.size()));
      num(static_cast<double>(failures));
      for (const EnvelopeMetric& m : kEnvelopeMetrics) {
        std::vector<double> values;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        std::int64_t lo_sample = -1;
        for (const auto& [v, sample] : found) {
          const double x = v->*m.value;
          if (!std::isfinite(x)) continue;  // no crossing
          values.push_back(x);
          if (x < lo) {
            lo = x;
            lo_sample = sample;
          }
          hi = std::max(hi, x);
        }
        if (values.empty()) {
          for (int q = 0; q < 4; ++q) row.emplace_back(std::in_place_type<std::monostate>);
          continue;
        }
        const double half[] = {50.0};
        num(lo);
        num(static_cast<double>(lo_sample));
        num(Percentiles(values, half).front());
        num(hi);
      }
      t.AddRow(std::move(row));
    }
  }
  return t;
}

CampaignPlan PlanCampaign(const CaseFile& c, const MonteCarloOptions& o, const fs::path& dir) {
  if (const std::string problem = o.Validate(); !problem.empty()) throw std::invalid_argument("PlanCampaign: " + problem);
  CampaignPlan plan{c, o, dir, EffectiveRequest(c, o), {}, {}, {}, std::chrono::steady_clock::now()};
  plan.identity = IdentityOf(c, plan.request);
  ValidateDispersions(c, plan.request);
  PrepareCampaignFolder(dir, plan.identity, {c.path});
  plan.done = LoadSampleRecords(dir);
  if (o.only_sample) {
    const std::int64_t i = *o.only_sample;
    plan.todo.push_back(i);
    plan.done.erase(i);  // --sample reruns it
    const std::vector<double> values = DrawSample(plan.request.dispersions, plan.request.seed,
                                                  static_cast<std::uint64_t>(i),
                                                  static_cast<std::uint64_t>(plan.request.samples));
    WriteFileAtomically(dir / ("sample_" + std::to_string(i) + ".toml"),
                        "# lvlin montecarlo: sample " + std::to_string(i) + " of " + plan.identity.case_name +
                            " (seed " + std::to_string(plan.request.seed) +
                            "), dispersed; run it with lvlin run or simulate\n" + DispersedText(c, plan.request, values));
  } else {
    for (std::int64_t i = 0; i < plan.request.samples; ++i)
      if (o.shard.Contains(i) && !plan.done.count(i)) plan.todo.push_back(i);
  }
  return plan;
}

SampleRecord ComputeAndStoreSample(const CampaignPlan& plan, std::int64_t sample) {
  SampleRecord rec = RunSample(plan.case_file, plan.request, sample, plan.options.run);
  WriteFileAtomically(plan.dir / "samples" / SampleFileName(rec.sample), RecordJson(rec).dump(1) + "\n");
  return rec;
}

MonteCarloSummary FinishCampaign(const CampaignPlan& plan) {
  MonteCarloSummary summary;
  const std::map<std::int64_t, SampleRecord> done = LoadSampleRecords(plan.dir);
  summary.computed = static_cast<std::int64_t>(plan.todo.size());
  summary.resumed = static_cast<std::int64_t>(done.size()) - summary.computed;
  summary.complete = static_cast<std::int64_t>(done.size()) == plan.request.samples;
  if (summary.complete) {
    std::vector<SampleRecord> records;
    for (const auto& [i, rec] : done) records.push_back(rec);
    for (const SampleRecord& rec : records) summary.failures += rec.pass ? 0 : 1;
    summary.warnings = WriteCampaignTables(plan.dir, plan.identity, records, plan.options.plots);
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - plan.start).count();
  return summary;
}

MonteCarloSummary RunMonteCarlo(const CaseFile& c, const MonteCarloOptions& o, const fs::path& dir) {
  // --jobs N is N cores: N samples at a time, each sample's own sweeps and
  // scans serial (as each rank of lvlin-mpi), so --jobs 1 is one core.
  MonteCarloOptions sample_options = o;
  sample_options.run.threads = 1;
  const CampaignPlan plan = PlanCampaign(c, sample_options, dir);
  Progress progress("montecarlo samples", plan.todo.size());
  ParallelFor(plan.todo.size(), o.jobs, [&](std::size_t k) {
    ComputeAndStoreSample(plan, plan.todo[k]);
    progress.Step();
  });
  return FinishCampaign(plan);
}

MonteCarloSummary MergeCampaigns(const std::vector<fs::path>& parts, const fs::path& dir, bool plots) {
  if (parts.empty()) throw InputError({"", std::nullopt, "merge"}, "names no part folder");
  std::optional<CampaignIdentity> id;
  std::map<std::int64_t, SampleRecord> all;
  std::vector<fs::path> inputs;
  for (const fs::path& part : parts) {
    const fs::path idfile = part / "campaign.json";
    std::error_code ec;
    if (!fs::exists(idfile, ec))
      throw InputError({part.string(), std::nullopt, {}}, "is not a campaign folder (no campaign.json)");
    const CampaignIdentity pid = CampaignIdentity::FromJson(ReadFileBytes(idfile), idfile.string());
    if (id && !(pid == *id))
      throw InputError({part.string(), std::nullopt, {}},
                       "belongs to another campaign than " + parts.front().string() +
                           " (case, seed, sample count or dispersions differ)");
    id = pid;
    for (auto& [i, rec] : LoadSampleRecords(part)) {
      if (all.count(i))
        throw InputError({part.string(), std::nullopt, {}}, "repeats sample " + std::to_string(i) + " (also in another part)");
      all[i] = std::move(rec);
    }
    inputs.push_back(part);
  }
  std::vector<std::int64_t> missing;
  for (std::int64_t i = 0; i < id->samples && missing.size() < 5; ++i)
    if (!all.count(i)) missing.push_back(i);
  if (!missing.empty()) {
    std::string list;
    for (std::int64_t i : missing) list += (list.empty() ? "" : ", ") + std::to_string(i);
    throw InputError({"", std::nullopt, "merge"},
                     "the parts hold " + std::to_string(all.size()) + " of " + std::to_string(id->samples) +
                         " samples; missing " + list + (missing.size() == 5 ? ", ..." : ""));
  }
  const auto start = std::chrono::steady_clock::now();
  AtomicOutputDir out(dir, inputs);
  fs::create_directories(out.staging() / "samples");
  WriteFileAtomically(out.staging() / "campaign.json", id->Json());
  std::vector<SampleRecord> records;
  for (auto& [i, rec] : all) {
    WriteFileAtomically(out.staging() / "samples" / SampleFileName(i), RecordJson(rec).dump(1) + "\n");
    records.push_back(rec);
  }
  MonteCarloSummary summary;
  summary.resumed = static_cast<std::int64_t>(records.size());
  summary.complete = true;
  for (const SampleRecord& rec : records) summary.failures += rec.pass ? 0 : 1;
  summary.warnings = WriteCampaignTables(out.staging(), *id, records, plots);
  out.Commit();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace lvlin
