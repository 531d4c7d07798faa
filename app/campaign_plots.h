#pragma once
// Plots of campaigns, drawn by gnuplot (app/plots.h RunGnuplotScript):
//   sweep:        margins_<loop>  phase margin (deg), high- and low-frequency
//                                 gain margins (dB) against flight time (s),
//                                 the [criteria] as dashed lines, failing
//                                 points marked with a red star;
//                 modes           bending-mode frequency (Hz) and peak loop
//                                 gain (dB) against flight time, per mode.
//   Monte Carlo:  scatter_<a>_<b> two dispersed values, failed samples as red
//                                 stars (the misalignment study's picture);
//                 histogram_<c>   the distribution of an outcome;
//                 envelope_<loop> with sweeps per sample: phase margin (deg),
//                                 high- and low-frequency gain margins (dB)
//                                 against flight time (s), the band from the
//                                 smallest to the largest over the samples,
//                                 their median, the criteria dashed, times
//                                 whose smallest margin fails starred.
// Infinite margins (no crossing) are not drawn.

#include <filesystem>
#include <string>
#include <vector>

#include "app/plots.h"

namespace lvlin {

struct SweepResult;
struct CaseFile;
struct CampaignTable;

PlotResult PlotSweep(const SweepResult& sweep, const CaseFile& case_file, const std::filesystem::path& dir,
                     const PlotOptions& options = {});

/// The criteria an envelope figure draws.
struct EnvelopeCriteria {
  double phase_margin_deg = 0.0, gain_margin_hf_db = 0.0, gain_margin_lf_db = 0.0;
};

/// One envelope_<loop> figure per loop of the envelope table (app/montecarlo.h
/// EnvelopeTable); `name` titles them.
PlotResult PlotEnvelope(const CampaignTable& envelope, const std::vector<std::string>& loops,
                        const EnvelopeCriteria& criteria, const std::string& name,
                        const std::filesystem::path& dir, const PlotOptions& options = {});

/// Scatter of columns `x` and `y` of the samples table, failed rows (column
/// "verdict" not "pass") as stars; axis labels name the keys.
PlotResult PlotSampleScatter(const CampaignTable& samples, const std::string& x, const std::string& y,
                             const std::string& title, const std::filesystem::path& stem,
                             const PlotOptions& options = {});

/// Histogram of a numeric column (finite values of passing and failing rows).
PlotResult PlotHistogram(const CampaignTable& samples, const std::string& column, const std::string& title,
                         const std::filesystem::path& stem, const PlotOptions& options = {});

}  // namespace lvlin
