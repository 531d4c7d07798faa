#include "lib/modal_toml.h"

#include <algorithm>
#include <numbers>

#include "lib/closest_names.h"
#include "lib/errors.h"
#include "lib/format_number.h"

namespace lvlin {
namespace {

BendingPlane ParsePlane(const TomlTable& t, std::string_view key) {
  return t.Choice(key, {"pitch", "yaw"}, "pitch") == "pitch" ? BendingPlane::kPitch : BendingPlane::kYaw;
}

PunchPlaneAxes ParseAxes(const TomlTable& t, PunchPlaneAxes axes) {
  for (const char* which : {"displacement", "slope"}) {
    if (!t.Has(which)) continue;
    const std::string text = t.String(which);
    const auto c = ParseSignedComponent(text);
    if (!c)
      throw t.Error(which, "must be a Nastran component T1..T3 or R1..R3 with an optional sign, got '" + text + "'");
    (std::string_view(which) == "displacement" ? axes.displacement : axes.slope) = *c;
  }
  return axes;
}

std::vector<PunchModeSelection> ParseSelection(const TomlTable& parent, std::string_view key) {
  std::vector<PunchModeSelection> out;
  for (const TomlTable& t : parent.TableArray(key)) {
    PunchModeSelection sel;
    const long long mode = t.Integer("mode");
    if (mode <= 0) throw t.Error("mode", "must be a positive Nastran MODE number, got " + std::to_string(mode));
    sel.mode = static_cast<int>(mode);
    sel.name = t.String("name", "");
    if (t.Has("plane")) sel.plane = ParsePlane(t, "plane");
    if (t.Has("damping_ratio")) sel.damping_ratio = t.Number("damping_ratio", NumberRule::kNonNegative);
    sel.generalized_mass_kg = t.Number("generalized_mass_kg", 1.0, NumberRule::kPositive);
    out.push_back(sel);
  }
  return out;
}

PunchMapping ParsePunchMapping(const TomlTable& t) {
  PunchMapping m;
  const TomlTable grids = t.Table("grids");
  for (const std::string& station : grids.Keys()) {
    const long long grid = grids.Integer(station);
    if (grid <= 0) throw grids.Error(station, "grid id must be positive, got " + std::to_string(grid));
    m.station_grids.emplace_back(station, static_cast<int>(grid));
  }
  if (auto p = t.OptionalTable("pitch")) m.pitch = ParseAxes(*p, m.pitch);
  if (auto y = t.OptionalTable("yaw")) m.yaw = ParseAxes(*y, m.yaw);
  m.damping_ratio = t.Number("damping_ratio", 0.0, NumberRule::kNonNegative);
  if (t.Has("mode_count")) {
    const long long n = t.Integer("mode_count");
    if (n <= 0) throw t.Error("mode_count", "must be positive, got " + std::to_string(n));
    m.expected_mode_count = static_cast<int>(n);
  }
  m.modes = ParseSelection(t, "modes");
  return m;
}

// A condition given inline: [[modes.condition.mode]] tables.
ModalCondition ReadInlineCondition(const TomlTable& c, double t, const ModalData& data, const std::string& file) {
  ModalCondition cond;
  cond.flight_time_s = t;
  cond.source = file;
  const auto ns = data.stations.size(), nl = data.load_stations.size();
  for (const TomlTable& mt : c.TableArray("mode")) {
    BendingMode m;
    m.name = mt.String("name");
    if (!mt.Has("plane")) throw mt.Error("plane", "missing required key (pitch or yaw)");
    m.plane = ParsePlane(mt, "plane");
    const bool hz = mt.Has("freq_hz"), omega = mt.Has("omega_rad_s");
    if (hz == omega) throw mt.Error(hz ? "omega_rad_s" : "", "give the frequency once: freq_hz or omega_rad_s");
    m.omega_rad_s = hz ? 2.0 * std::numbers::pi * mt.Number("freq_hz", NumberRule::kPositive)
                       : mt.Number("omega_rad_s", NumberRule::kPositive);
    m.damping_ratio = mt.Number("damping_ratio", NumberRule::kNonNegative);
    m.input_generalized_mass_kg = mt.Number("generalized_mass_kg", 1.0, NumberRule::kPositive);
    auto shape = [&](std::string_view key, std::size_t n, const char* what) {
      const std::vector<double> v = mt.NumberArray(key);
      if (v.size() != n)
        throw mt.Error(key, "expected " + Counted(n, "value") + " (one per " + what + "), got " +
                                std::to_string(v.size()));
      return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
    };
    m.displacement = shape("displacement", ns, "entry of modes.stations");
    m.slope = shape("slope", ns, "entry of modes.stations");
    m.bending_moment = nl > 0 ? shape("bending_moment", nl, "entry of modes.load_stations") : Eigen::VectorXd();
    NormalizeToUnitModalMass(m);
    cond.modes.push_back(std::move(m));
  }
  return cond;
}

// [modes.adjust.<mode>]: the mode's frequency and damping ratio changed in
// every condition, f -> f freq_scale + freq_offset_hz and
// zeta -> zeta damping_scale + damping_offset.
void ApplyModeAdjustments(const TomlTable& adjust, ModalData& data) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  for (const std::string& name : adjust.Keys()) {
    const TomlTable t = adjust.Table(name);
    const double freq_scale = t.Number("freq_scale", 1.0, NumberRule::kPositive);
    const double freq_offset_hz = t.Number("freq_offset_hz", 0.0);
    const double damping_scale = t.Number("damping_scale", 1.0, NumberRule::kNonNegative);
    const double damping_offset = t.Number("damping_offset", 0.0);
    for (ModalCondition& c : data.conditions) {
      const std::string at = "t = " + FormatNumber(c.flight_time_s, 6) + " s";
      const auto mode = std::find_if(c.modes.begin(), c.modes.end(), [&](const BendingMode& m) { return m.name == name; });
      if (mode == c.modes.end()) {
        std::vector<std::string> names;
        for (const BendingMode& m : c.modes) names.push_back(m.name);
        const std::string hint = ClosestKnownHint(name, names);
        throw adjust.Error(name, "no mode of the condition at " + at + " is named '" + name + "'" +
                                     (hint.empty() ? std::string(" (it has no modes)") : hint));
      }
      const double f_hz = mode->omega_rad_s / kTwoPi * freq_scale + freq_offset_hz;
      if (!(f_hz > 0))
        throw t.Error(t.Has("freq_offset_hz") ? "freq_offset_hz" : "freq_scale",
                      "makes the frequency at " + at + " " + FormatNumber(f_hz, 6) + " Hz; it must stay positive");
      const double zeta = mode->damping_ratio * damping_scale + damping_offset;
      if (!(zeta >= 0))
        throw t.Error(t.Has("damping_offset") ? "damping_offset" : "damping_scale",
                      "makes the damping ratio at " + at + " " + FormatNumber(zeta, 6) + "; it must stay >= 0");
      mode->omega_rad_s = kTwoPi * f_hz;
      mode->damping_ratio = zeta;
    }
  }
}

}  // namespace

ModalData ReadModalSection(const TomlTable& modes, const TomlDocument& doc) {
  ModalData data;
  data.stations = modes.StringArray("stations");
  if (data.stations.empty()) throw modes.Error("stations", "names no station");
  data.load_stations = modes.StringArray("load_stations", {});

  std::optional<PunchMapping> shared;
  if (auto punch = modes.OptionalTable("punch")) shared = ParsePunchMapping(*punch);

  const std::vector<TomlTable> conds = modes.TableArray("condition");
  if (conds.empty()) throw modes.Error("condition", "no flight condition (give [[modes.condition]] entries)");
  for (const TomlTable& c : conds) {
    const double t = c.Number("flight_time_s");
    const bool csv = c.Has("csv"), punch = c.Has("punch"), inline_modes = c.Has("mode");
    if (int(csv) + int(punch) + int(inline_modes) != 1)
      throw c.Error("", "give exactly one of csv, punch and [[" + c.path().substr(0, c.path().rfind('[')) +
                            ".mode]] tables");
    if (inline_modes) {
      data.conditions.push_back(ReadInlineCondition(c, t, data, doc.file()));
      continue;
    }
    if (csv) {
      if (c.Has("punch_modes")) throw c.Error("punch_modes", "only with punch");
      data.conditions.push_back(ReadModalCsv(doc.Resolve(c.String("csv")), t, data.stations, data.load_stations));
      continue;
    }
    if (!shared) throw c.Error("punch", "needs the grid mapping [modes.punch]");
    if (!data.load_stations.empty())
      throw c.Error("punch",
                    "modes.load_stations need modal bending-moment data, which a punch eigenvector "
                    "file does not hold; use the CSV form for this condition");
    PunchMapping mapping = *shared;
    if (c.Has("punch_modes")) mapping.modes = ParseSelection(c, "punch_modes");
    data.conditions.push_back(ReadModalPunch(doc.Resolve(c.String("punch")), t, data.stations, mapping));
  }
  if (auto adjust = modes.OptionalTable("adjust")) ApplyModeAdjustments(*adjust, data);
  ValidateModalData(data, doc.file());
  return data;
}

ModalData LoadModalData(const std::filesystem::path& toml_file) {
  const TomlDocument doc = TomlDocument::Load(toml_file);
  ModalData data = ReadModalSection(doc.root().Table("modes"), doc);
  doc.RejectUnknownKeys();
  return data;
}

}  // namespace lvlin
