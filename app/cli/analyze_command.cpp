// `lvlin analyze MODEL --out DIR [--bode IN:OUT ...] [--loop IN:OUT ...]
//                 [--loop-sign S] [--disk-skew SIGMA] [--hz MIN:MAX:N] [--method M]
//                 [--no-plots]`
//
// Analyses a linear model from a file (.mat, .json, or a Matrix Market
// folder, see lib/model_io.h): eigen table, Bode data, every stability margin
// and the disk margin (analysis/disk_margins.h) of each requested loop, plots; writes DIR/report.json, DIR/report.md and
// the plots. IN and OUT are signal names or 1-based indices.
//
//   --bode IN:OUT   frequency response G(OUT <- IN); repeatable. Default: every
//                   input/output pair when there are at most 16, else the
//                   first 16 in input-major order (a note in the report says so).
//                   Loop pairs are always added.
//   --loop IN:OUT   loop transfer L = S * G(OUT <- IN) under unity negative
//                   feedback u = -y; repeatable; margins at every crossing.
//   --loop-sign S   S = +1 (default: OUT is the feedback signal) or -1 (the
//                   plant's own closure is u = +y, as at a GNC-output opening).
//   --disk-skew SIGMA  skew of the loops' disk margins, in [-1, 1]: 0
//                   (default) balanced, +1 S-based, -1 T-based.
//   --hz MIN:MAX:N  log grid in Hz, default 0.01:1000:2000; N at most 100000;
//                   points around each lightly damped mode are added to it.
//   --method M      how G(j w) is evaluated for the Bode data and the margins
//                   (analysis/frequency_response.h): auto (default: chosen by
//                   size and structure), dense (balanced Hessenberg), sparse
//                   (KLU) or bordered (Schur complement of the border of a
//                   bordered block-diagonal A, e.g. modes + rigid body).
//   --no-plots      numbers only. Without gnuplot on PATH plots are skipped
//                   with one warning; the numbers are unaffected.
//
// Exit status 0 on success, 2 on bad input (nothing written), 1 on an
// internal error. Every result is computed before the output folder is
// created, and the folder is written through AtomicOutputDir, so a failed
// run leaves neither a half-written nor a staging folder.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "app/cli/command.h"
#include "analysis/eigen_decomposition.h"
#include "analysis/disk_margins.h"
#include "analysis/eigen_table.h"
#include "analysis/frequency_response.h"
#include "analysis/margins.h"
#include "analysis/modal_bode.h"
#include "analysis/modal_grid.h"
#include "app/plots.h"
#include "app/report.h"
#include "lib/format_number.h"
#include "lib/errors.h"
#include "lib/linear_model_ops.h"
#include "lib/model_io.h"
#include "lib/output_dir.h"
#include "lib/parse_number.h"

namespace lvlin::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultHz = "0.01:1000:2000";
constexpr std::size_t kMaxDefaultPairs = 16;

struct AnalyzeOptions {
  std::string model;
  std::string out;
  std::vector<std::string> bode;
  std::vector<std::string> loops;
  std::string loop_sign = "+1";
  std::string disk_skew = "0";
  std::string hz = kDefaultHz;
  std::string method = "auto";
  bool no_plots = false;
};

struct Pair {
  int input;   // 0-based
  int output;  // 0-based
  bool operator==(const Pair&) const = default;
};

/// "IN:OUT" -> indices, names or 1-based indices; `option` names the flag.
Pair ParsePair(const std::string& text, const std::string& option, const LinearModel& model,
               const std::string& source) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size() ||
      text.find(':', colon + 1) != std::string::npos)
    throw InputError(InputLocation{"", std::nullopt, option},
                     "expected IN:OUT (signal names or 1-based indices), got '" + text + "'");
  return {ResolveSignalIndex(model.input_names, text.substr(0, colon), "input", source),
          ResolveSignalIndex(model.output_names, text.substr(colon + 1), "output", source)};
}

double ParseLoopSign(const std::string& text) {
  if (text == "1" || text == "+1") return 1.0;
  if (text == "-1") return -1.0;
  throw InputError(InputLocation{"", std::nullopt, "--loop-sign"},
                   "must be +1 or -1, got '" + text + "'");
}

double ParseDiskSkew(const std::string& text) {
  double v = 0.0;
  if (!ParseDouble(text, v) || !(v >= -1.0 && v <= 1.0))
    throw InputError(InputLocation{"", std::nullopt, "--disk-skew"},
                     "must be a number in [-1, 1], got '" + text + "'");
  return v;
}

/// The response of L = sign * G from that of G.
BodeCurve SignedLoopResponse(BodeCurve g, double sign) {
  if (sign == 1.0) return g;
  const double shift_db = 20.0 * std::log10(std::abs(sign));
  for (auto& m : g.mag_db) m += shift_db;
  if (sign < 0)
    for (auto& p : g.phase_deg) p += 180.0;
  for (auto& r : g.response) r *= sign;
  return g;
}

int RunAnalyze(const AnalyzeOptions& opt) {
  // 1. Everything the user gave, checked before anything is written.
  const FrequencyGridSpec grid = ParseHzSpec(opt.hz);
  const double sign = ParseLoopSign(opt.loop_sign);
  DiskMarginOptions disk_options;
  disk_options.skew = ParseDiskSkew(opt.disk_skew);
  FrequencyResponseOptions fr;
  fr.method = ParseFrequencyResponseMethod(opt.method);
  LinearModel model = ImportLinearModel(opt.model);
  ValidateLinearModel(model, opt.model);
  CheckReplaceableOutputDir(opt.out, {opt.model});

  std::vector<Pair> loops;
  for (const auto& text : opt.loops) loops.push_back(ParsePair(text, "--loop", model, opt.model));

  AnalysisReport report;
  report.title = "lvlin analyze: " + fs::path(opt.model).filename().string();
  report.model_file = opt.model;
  report.grid = grid;

  std::vector<Pair> bode;
  auto add_bode = [&bode](Pair p) {
    if (std::find(bode.begin(), bode.end(), p) == bode.end()) bode.push_back(p);
  };
  for (const auto& text : opt.bode) add_bode(ParsePair(text, "--bode", model, opt.model));
  if (opt.bode.empty()) {
    const std::size_t all =
        static_cast<std::size_t>(model.num_inputs()) * static_cast<std::size_t>(model.num_outputs());
    for (int i = 0; i < model.num_inputs(); ++i)
      for (int o = 0; o < model.num_outputs(); ++o)
        if (bode.size() < kMaxDefaultPairs) add_bode({i, o});
    if (all > kMaxDefaultPairs)
      report.notes.push_back("no --bode given: the first " + std::to_string(kMaxDefaultPairs) +
                             " of " + std::to_string(all) +
                             " input/output pairs (input-major order) are shown; choose pairs "
                             "with --bode IN:OUT");
    else if (all > 0)
      report.notes.push_back("no --bode given: every input/output pair is shown");
  }
  for (const auto& l : loops) add_bode(l);

  // 2. The numbers.
  report.model = model;
  // One eigendecomposition of A (LAPACK), shared by the eigen table and the margins.
  const auto eigen = std::make_shared<const EigenDecomposition>(ComputeEigenDecomposition(model.A));
  report.eigen = ComputeEigenTable(model, *eigen);
  // The log grid with points around every lightly damped mode, so each peak
  // is tabulated and drawn within 0.1 dB (analysis/modal_grid.h).
  std::vector<std::complex<double>> eigenvalues;
  for (const EigenEntry& e : report.eigen) eigenvalues.push_back(e.value);
  const std::vector<double> freq_hz = ModalResponseGridHz(grid, eigenvalues);
  std::vector<IoPair> io;
  for (const auto& p : bode) io.push_back({p.input, p.output});
  // Modal where it is checked to match the exact solve (analysis/modal_bode.h).
  if (!io.empty()) {  // empty would mean "all"
    const ModalBodeOptions modal;
    ModalBodeSummary how;
    report.bode = ComputeModalBodes(model, io, freq_hz, *eigen, fr, modal, &how);
    if (how.modal)
      report.notes.push_back(
          "Bode data: " + std::to_string(how.modal_points) + " of " + std::to_string(freq_hz.size()) +
          " frequencies from the modal form G = D + sum r_k / (s - lambda_k), checked against the exact solve at " +
          std::to_string(how.checks) + " frequencies (the damped frequency of every mode in range among them; " +
          std::to_string(how.failed_checks) + " off by more than " +
          FormatNumber(modal.max_relative_error, 2) + ", largest passing difference " +
          FormatNumber(how.max_checked_error, 2) + " relative); the other " + std::to_string(how.exact_points) +
          " solved exactly");
  }
  MarginOptions margin_options;
  margin_options.frequency_response_method = fr.method;
  margin_options.open_loop_eigen = eigen;
  disk_options.search = margin_options;
  for (const auto& l : loops) {
    LoopAnalysis loop;
    loop.sign = sign;
    loop.margins = ComputeLoopMargins(model, l.input, l.output, sign, margin_options);
    DiskMarginOptions loop_disk = disk_options;  // A_cl decomposed once, by the margins
    loop_disk.closed_loop = loop.margins.closed_loop_classification;
    loop.disk = ComputeLoopDiskMargin(model, l.input, l.output, sign, loop_disk);
    const auto it = std::find(bode.begin(), bode.end(), l);  // always there: loops join bode
    loop.loop_response = SignedLoopResponse(report.bode[static_cast<std::size_t>(it - bode.begin())], sign);
    report.loops.push_back(std::move(loop));
  }
  // Two loops or more: their simultaneous disk margin, every loop broken at
  // once (L = S G(outputs <- inputs), k x k), beside the loop-at-a-time ones.
  if (loops.size() >= 2) {
    std::vector<int> ins, outs;
    for (const auto& l : loops) {
      ins.push_back(l.input);
      outs.push_back(l.output);
    }
    const auto repeats = [](std::vector<int> v) {
      std::sort(v.begin(), v.end());
      return std::adjacent_find(v.begin(), v.end()) != v.end();
    };
    if (repeats(ins) || repeats(outs)) {
      report.notes.push_back("no simultaneous disk margin: the --loop pairs share an input or an output, so they "
                             "are not separate loops of one feedback system");
    } else {
      DiskMarginSet set{"loops", {}, "the model's inputs and outputs as given", {}};
      for (const auto& l : loops)
        set.loops.push_back(model.input_names[static_cast<std::size_t>(l.input)] + " -> " +
                            model.output_names[static_cast<std::size_t>(l.output)]);
      set.margin = ComputeMultiLoopDiskMargin(model, ins, outs, sign, disk_options);
      report.sections.push_back(DiskMarginSetsSection({set}, disk_options.skew, "--disk-skew",
                                                      "the model as given, every --loop broken at once"));
    }
  }

  // 3. The output folder, atomically.
  AtomicOutputDir out(opt.out, {opt.model});
  if (!opt.no_plots) {
    const PlotResult plots = PlotReport(report, out.staging());
    for (const auto& f : plots.files) report.plots.push_back(f.filename().string());
    report.warnings.insert(report.warnings.end(), plots.warnings.begin(), plots.warnings.end());
  }
  WriteReportJson(report, out.staging() / "report.json");
  WriteReportMarkdown(report, out.staging() / "report.md");
  out.Commit();

  for (const auto& w : report.warnings) std::cerr << "lvlin: warning: " << w << "\n";
  std::cout << "lvlin analyze: wrote " << out.final_dir().string() << " (report.json, report.md";
  if (!report.plots.empty()) std::cout << ", " << lvlin::Counted(static_cast<long long>(report.plots.size()), "plot file");
  std::cout << "): " << lvlin::Counted(model.num_states(), "state") << ", "
            << lvlin::Counted(static_cast<long long>(report.bode.size()), "Bode pair") << ", "
            << lvlin::Counted(static_cast<long long>(report.loops.size()), "loop") << "\n";
  return 0;
}

const bool registered_analyze = RegisterCommand([](CLI::App& app) -> Handler {
  auto opts = std::make_shared<AnalyzeOptions>();
  auto* sub = app.add_subcommand(
      "analyze",
      "Analyse a linear model (.mat, .json or Matrix Market folder): eigenvalues, Bode data, "
      "stability margins at every crossing, plots; writes DIR/report.json, DIR/report.md");
  sub->add_option("model", opts->model, "Model file: .mat (A,B,C,D + names), .json, or mtx folder")
      ->required();
  sub->add_option("--out", opts->out, "Output folder (replaced atomically)")->required();
  sub->add_option("--bode", opts->bode,
                  "IN:OUT pair for a frequency response (names or 1-based indices); repeatable. "
                  "Default: all pairs when at most 16")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--loop", opts->loops,
                  "IN:OUT loop: L = S*G(OUT <- IN) under unity negative feedback; margins at "
                  "every crossing; repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--loop-sign", opts->loop_sign,
                  "S in L = S*G: +1 (default) or -1 when the plant closes with u = +y");
  sub->add_option("--disk-skew", opts->disk_skew,
                  "Skew of the loops' disk margins in [-1, 1]: 0 balanced (default), +1 S-based, -1 T-based")
      ->default_str("0");
  sub->add_option("--hz", opts->hz, "Frequency grid MIN:MAX:N in Hz (log spacing)")
      ->default_str(kDefaultHz);
  sub->add_option("--method", opts->method,
                  "Frequency-response method: auto (by size and structure), dense (Hessenberg), "
                  "sparse (KLU) or bordered (Schur complement of the border)")
      ->default_str("auto");
  sub->add_flag("--no-plots", opts->no_plots, "Write no plots (numbers only)");
  return {sub, [opts] { return RunAnalyze(*opts); }};
});

}  // namespace
}  // namespace lvlin::cli
