#pragma once
// A case file as the application reads it: parsed once into the vehicle
// (models/case_loader.h), the analysis request ([analysis],
// app/analysis_request.h), the CSI criteria ([criteria], app/case_criteria.h)
// and the campaign requests ([sweep], [montecarlo], here), each section by
// the layer that uses it, with errors that name file, line and key.
//
//   const CaseFile c = LoadCaseFile("cases/liftoff.toml");
//   RunCaseResult r = RunCase(c.vehicle, c.analysis, {.criteria = c.criteria});
//
// Campaign sections (README, "Campaigns"):
//
//   [sweep]                       # lvlin sweep: margins across the flight
//   flight_times_s = [0, 20, 40]  # strictly increasing, >= initial.time_s; or
//   start_s = 0.0                 #   a range of `count` equally spaced times
//   stop_s = 110.0                #   from start_s to stop_s (both included)
//   count = 12
//   save_models = false           # also write every point's linear models
//
//   [montecarlo]                  # lvlin montecarlo: dispersed vehicles
//   samples = 1000                # >= 1
//   seed = 1                      # 0 .. 2^63-1; --seed overrides it
//   sampling = "random"           # or "latin_hypercube"
//   [[montecarlo.dispersion]]     # app/dispersion.h
//   key = "thrust.misalignment_pitch_deg"
//   distribution = "gaussian"     # uniform, gaussian, grid, circle
//   sigma = 0.05

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "analysis/csi.h"
#include "app/analysis_request.h"
#include "app/dispersion.h"
#include "app/sample_flight.h"
#include "lib/errors.h"
#include "models/vehicle_params.h"

namespace lvlin {

class TomlDocument;
class TomlTable;

/// [sweep]: the flight times of `lvlin sweep`.
struct SweepRequest {
  std::vector<double> flight_times_s;  ///< strictly increasing [s]
  bool save_models = false;
  InputLocation where;
};

/// [montecarlo]: the samples of `lvlin montecarlo`.
struct MonteCarloRequest {
  std::int64_t samples = 0;
  std::uint64_t seed = 1;
  Sampling sampling = Sampling::kIndependent;
  std::vector<DispersionSpec> dispersions;
  /// `linear = false`: no linear analysis per sample, the flight alone.
  bool linear = true;
  /// `sweep = true`: each sample is also swept over the case's [sweep]
  /// flight times (its own flight through them, app/sweep.h), for the
  /// margin envelope across samples; the times, from [sweep].
  bool sweep = false;
  std::vector<double> sweep_times_s;
  /// [montecarlo.simulation]: each sample's nonlinear flight (app/sample_flight.h).
  std::optional<FlightRequest> flight;
  std::vector<std::string> flight_peaks;  ///< its peak columns, resolved on the case's plant
  InputLocation where;
};

struct CaseFile {
  std::filesystem::path path;  ///< as the user gave it
  std::string text;            ///< the file's bytes (a sample's dispersed case is made from them)
  VehicleCase vehicle;
  AnalysisRequest analysis;
  CsiCriteria criteria;
  std::optional<SweepRequest> sweep;
  std::optional<MonteCarloRequest> montecarlo;
};

/// Reads and checks the whole case file once (LoadCase's checks included,
/// and the [analysis] signal names against the plant's registry).
/// Throws InputError "file:line: key: problem".
CaseFile LoadCaseFile(const std::filesystem::path& path);

/// The same for case text (a dispersed sample): `display_name` is used in
/// messages and relative table paths resolve against `base_dir`.
CaseFile LoadCaseText(const std::string& text, const std::string& display_name,
                      const std::filesystem::path& base_dir, const std::string& default_name);

/// [sweep] and [montecarlo] of a parsed document (nullopt when absent).
/// The sweep's times are checked against the case's initial time by
/// LoadCaseFile; `case_text` gives the dispersions their nominal values.
std::optional<SweepRequest> ReadSweepRequest(const TomlTable& root);
std::optional<MonteCarloRequest> ReadMonteCarloRequest(const TomlTable& root, const std::string& case_text);

}  // namespace lvlin
