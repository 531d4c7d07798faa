#pragma once
// Monte Carlo campaigns (`lvlin montecarlo`): the case's vehicle dispersed
// by its [montecarlo] section (app/case_file.h, app/dispersion.h), every
// sample analysed as `lvlin run` does at the case's flight time, and the
// verdicts summarised with their statistics.
//
//   1. Identity: the campaign is fixed by the case text, the seed, the
//      sample count, the sampling and the dispersions (campaign.json). An
//      output folder holding another campaign is refused; one holding the
//      same campaign is resumed: finished samples are kept, not recomputed.
//   2. Samples, in parallel (--jobs): sample i draws its values from its own
//      streams (seed, i, dimension) (lib/random_stream.h), so the values and
//      results do not depend on threads, shards or processes; the dispersed
//      case text is loaded and run (RunCase), and flown when the case asks
//      for it ([montecarlo.simulation], app/sample_flight.h); a failure (trim, analysis, a
//      dispersed value the case loader refuses) is the sample's status, never
//      the end of the campaign. Each sample is written as it finishes
//      (samples/<i>.json, atomically).
//   3. Tables (when every sample of the campaign is present): samples.csv/json
//      (one row per sample: dispersed values, every loop's verdict numbers,
//      status); with `sweep = true`, envelope.csv/json (every margin's
//      minimum, median and maximum across the samples at each flight time
//      of the sweep, each sample swept on its own flight); summary.json/md
//      (mean, standard deviation, percentiles, min and max with their
//      sample, failure probability with its 95 % Clopper-Pearson interval),
//      plots. The tables are a function of the sample records alone: a
//      merge of shards gives the same bytes.
//
// Shards (--shard K/N) compute samples i with i mod N = K - 1 into their own
// folders; MergeCampaigns joins them.

#include <chrono>
#include <cstdint>
#include <map>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/campaign_table.h"
#include "app/case_file.h"
#include "app/loop_verdict.h"
#include "app/run_case.h"

namespace lvlin {

/// One share of a campaign: samples i with i mod count == index - 1.
struct ShardSpec {
  std::int64_t index = 1;  ///< 1 .. count
  std::int64_t count = 1;
  bool Contains(std::int64_t sample) const { return sample % count == index - 1; }
};

/// Parses "K/N" (1 <= K <= N); InputError at --shard otherwise.
ShardSpec ParseShard(const std::string& text);

struct MonteCarloOptions {
  RunCaseOptions run;
  int jobs = 0;                               ///< cores: samples at a time, one on each; 0: every core
  bool plots = true;
  std::optional<std::uint64_t> seed;          ///< overrides [montecarlo] seed
  std::optional<std::int64_t> samples;        ///< overrides [montecarlo] samples
  ShardSpec shard;
  std::optional<std::int64_t> only_sample;    ///< --sample I: this sample only, plus its case file
  /// "" or the first bad field (lib/option_check.h): jobs >= 0, shard
  /// 1 <= index <= count. `samples` and `only_sample` are a command's input
  /// and depend on the case: EffectiveRequest refuses them (InputError at
  /// --samples, --sample). `run` is checked where it is used. Defined in
  /// app/campaign_options.cpp.
  std::string Validate() const;
};

/// One flight time of a sample's sweep ([montecarlo] sweep = true).
struct SampleSweepPoint {
  double flight_time_s = 0.0;
  std::string status = "ok";  ///< "ok" or the point's failure (its trim, ...)
  std::vector<LoopVerdict> verdicts;
};

struct SampleRecord {
  std::int64_t sample = 0;
  std::vector<double> values;       ///< one per dispersion, in the key's unit
  std::string status = "ok";        ///< "ok" or "failed"
  std::string message;              ///< the failure's message
  std::vector<LoopVerdict> verdicts;
  /// The nonlinear flight ([montecarlo.simulation]; flight_status empty
  /// without one): "ok" or "diverged", its message (the divergence, or the
  /// limits exceeded), one peak per campaign peak column, limits met.
  std::string flight_status, flight_message;
  std::vector<double> flight_peaks;
  bool flight_pass = false;
  /// The sample's sweep (sweep_status empty without one): "ok" or "failed"
  /// (its flight through the times failed: sweep_message), a point per
  /// flight time, every point ok and passing.
  std::string sweep_status, sweep_message;
  std::vector<SampleSweepPoint> sweep;
  bool sweep_pass = false;
  bool pass = false;                ///< ok, every verdict a pass, the flight and the sweep (if any) a pass
};

/// What fixes a campaign's results (campaign.json).
struct CampaignIdentity {
  std::string case_name;
  std::string case_hash;  ///< FNV-1a 64 of the case file's bytes, hex
  std::uint64_t seed = 1;
  std::int64_t samples = 0;
  std::string sampling;
  std::vector<std::string> dispersions;  ///< "key apply distribution"
  std::vector<std::string> loops;        ///< the loops every sample reports
  std::string flight;                    ///< the flight request (DescribeFlight), empty without one
  std::vector<std::string> peaks;        ///< the flight's peak columns
  std::vector<double> sweep_times_s;     ///< each sample's sweep, empty without one
  /// With a sweep: the criteria the envelope plots draw (deg, dB, dB).
  double criterion_phase_margin_deg = 0.0, criterion_gain_margin_hf_db = 0.0, criterion_gain_margin_lf_db = 0.0;
  std::string Json() const;
  static CampaignIdentity FromJson(const std::string& text, const std::string& file);
  bool operator==(const CampaignIdentity&) const = default;
};

CampaignIdentity IdentityOf(const CaseFile& case_file, const MonteCarloRequest& request);

/// The campaign request of the case with the options' overrides; InputError
/// when the case has no [montecarlo] section.
MonteCarloRequest EffectiveRequest(const CaseFile& case_file, const MonteCarloOptions& options);

/// The margin envelope of a campaign with sweeps: a row per flight time and
/// loop with the samples analysed there, the failures, and the minimum (with
/// its sample), median and maximum of every margin over the samples with a
/// crossing (envelope.csv/json).
CampaignTable EnvelopeTable(const CampaignIdentity& id, const std::vector<SampleRecord>& records);

/// Sample i alone (no files): its values, its dispersed case and its verdicts.
SampleRecord RunSample(const CaseFile& case_file, const MonteCarloRequest& request, std::int64_t sample,
                       const RunCaseOptions& run);

struct MonteCarloSummary {
  std::int64_t computed = 0, resumed = 0;  ///< samples run now, found done
  bool complete = false;                   ///< every sample present: tables written
  std::int64_t failures = 0;               ///< samples that are not a pass (complete only)
  double seconds = 0.0;
  std::vector<std::string> warnings;
};

/// A campaign ready to run: its request, identity, folder (prepared: new,
/// or the same campaign's, resumed), the finished samples and the ones to
/// compute (this shard's, or --sample's).
struct CampaignPlan {
  const CaseFile& case_file;
  MonteCarloOptions options;
  std::filesystem::path dir;
  MonteCarloRequest request;
  CampaignIdentity identity;
  std::map<std::int64_t, SampleRecord> done;
  std::vector<std::int64_t> todo;
  std::chrono::steady_clock::time_point start;
};

/// The finished samples of a campaign folder, by index (files that do not
/// parse are left for recomputation: an interrupted write leaves only a
/// hidden temporary).
std::map<std::int64_t, SampleRecord> LoadSampleRecords(const std::filesystem::path& dir);

/// Step 1: checks the options (std::invalid_argument "PlanCampaign:
/// <Validate()>") and the request (bad dispersions, another campaign in
/// `dir`: InputError), prepares the folder and lists the work.
CampaignPlan PlanCampaign(const CaseFile& case_file, const MonteCarloOptions& options,
                          const std::filesystem::path& dir);
/// Step 2 for one sample: RunSample, then samples/<i>.json atomically.
/// Thread-safe; any process may compute any sample of the plan.
SampleRecord ComputeAndStoreSample(const CampaignPlan& plan, std::int64_t sample);
/// Step 3: the tables from every sample file, when the campaign is complete.
MonteCarloSummary FinishCampaign(const CampaignPlan& plan);

/// Steps 1 to 3 into `dir`, the samples on options.jobs threads.
MonteCarloSummary RunMonteCarlo(const CaseFile& case_file, const MonteCarloOptions& options,
                                const std::filesystem::path& dir);

/// Joins shard folders into `dir` (tables as a single run writes them).
/// InputError for parts of different campaigns, a missing or duplicated
/// sample, or a part that is not a campaign folder.
MonteCarloSummary MergeCampaigns(const std::vector<std::filesystem::path>& parts, const std::filesystem::path& dir,
                                 bool plots);

/// The samples table of complete records (sample order).
CampaignTable SamplesTable(const CampaignIdentity& id, const std::vector<SampleRecord>& records);

}  // namespace lvlin
