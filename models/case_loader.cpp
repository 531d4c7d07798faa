#include "models/case_loader.h"

#include <algorithm>
#include <map>
#include <cmath>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "lib/closest_names.h"
#include "lib/format_number.h"
#include "lib/modal_toml.h"
#include "lib/table.h"
#include "lib/toml_reader.h"
#include "models/launch_vehicle_plant.h"
#include "models/slice_aerodynamics.h"

namespace lvlin {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::string Num(double v) { return FormatNumber(v, 6); }

InputLocation WithLine(InputLocation at, int line) {
  if (line > 0) at.line = line;
  return at;
}

// ------------------------------------------------------------- table columns

// One column of a table, inline in the TOML file or from a CSV file.
struct Column {
  std::string name;
  std::vector<double> values;
  std::vector<int> lines;  // source line of every value
  InputLocation where;     // file and key (inline) or file and column (CSV)
  InputLocation At(size_t i) const { return WithLine(where, i < lines.size() ? lines[i] : 0); }
};

// The columns of a table section: inline arrays named like the columns, or
// `csv = "file.csv"` (relative to the case file) with the same column names
// in its header. Unused CSV columns are reported like unknown keys.
class ColumnSource {
 public:
  ColumnSource(const TomlTable& table, const TomlDocument& doc) : table_(table) {
    if (table.Has("csv")) {
      const std::string rel = table.String("csv");
      const std::filesystem::path resolved = doc.Resolve(rel);
      std::filesystem::path shown(rel);
      if (shown.is_relative()) shown = std::filesystem::path(doc.file()).parent_path() / shown;
      try {
        csv_ = ReadCsv(resolved, shown.lexically_normal().string());
      } catch (const InputError& e) {
        if (e.problem() == "cannot open CSV file")
          throw InputError(table.Where("csv"), "cannot open CSV file '" + resolved.string() + "'");
        throw;
      }
      have_csv_ = true;
    }
  }

  bool Has(const std::string& name) const {
    if (!have_csv_) return table_.Has(name);
    return std::find(csv_.header.begin(), csv_.header.end(), name) != csv_.header.end();
  }

  Column Get(const std::string& name, NumberRule rule = NumberRule::kFinite) {
    Column c;
    c.name = name;
    if (!have_csv_) {
      c.values = table_.NumberArray(name, rule, &c.lines);
      c.where = table_.Where(name);
      if (c.values.empty()) throw table_.Error(name, "table is empty");
    } else {
      const int idx = csv_.Column(name);
      used_.insert(name);
      c.values = csv_.columns[idx];
      c.lines = csv_.row_lines;
      c.where = {csv_.file, std::nullopt, name};
      for (size_t i = 0; i < c.values.size(); ++i) CheckRule(c.values[i], rule, c.At(i));
    }
    return c;
  }

  // Optional column: `fallback` (one value per row of `like`) when absent.
  Column GetOr(const std::string& name, const Column& like, double fallback,
               NumberRule rule = NumberRule::kFinite) {
    if (Has(name)) return Get(name, rule);
    Column c = like;
    c.name = name;
    std::fill(c.values.begin(), c.values.end(), fallback);
    return c;
  }

  // Every column the same length as `x`.
  static void SameLength(const Column& x, const Column& y) {
    if (y.values.size() != x.values.size())
      throw InputError(y.where, "has " + std::to_string(y.values.size()) + " values but " + x.name +
                                    " has " + std::to_string(x.values.size()));
  }

  void RejectUnknownColumns() const {
    if (!have_csv_) return;
    for (const auto& h : csv_.header) {
      if (used_.count(h)) continue;
      std::string best;
      int best_d = 1 << 30;
      for (const auto& u : used_)
        if (int d = EditDistance(h, u); d < best_d) best_d = d, best = u;
      std::string msg = "unknown column";
      if (!best.empty() && best_d <= std::max<int>(2, static_cast<int>(h.size()) / 3))
        msg += "; did you mean '" + best + "'?";
      throw InputError({csv_.file, csv_.header_line, h}, msg);
    }
  }

  static void CheckRule(double v, NumberRule rule, const InputLocation& at) {
    switch (rule) {
      case NumberRule::kFinite: break;
      case NumberRule::kPositive:
        if (!(v > 0)) throw InputError(at, "must be positive, got " + Num(v));
        break;
      case NumberRule::kNonNegative:
        if (!(v >= 0)) throw InputError(at, "must be non-negative, got " + Num(v));
        break;
      case NumberRule::kUnitInterval:
        if (!(v >= 0 && v <= 1)) throw InputError(at, "must be in [0, 1], got " + Num(v));
        break;
    }
  }

 private:
  TomlTable table_;
  bool have_csv_ = false;
  CsvData csv_;
  std::set<std::string> used_;
};

Table1D MakeTable(const Column& x, const Column& y, double y_scale = 1.0) {
  ColumnSource::SameLength(x, y);
  std::vector<double> v = y.values;
  for (double& e : v) e *= y_scale;
  return Table1D(x.values, std::move(v), x.where, x.lines);
}

// A 1-D table section with abscissa `x_name` and ordinate `y_name`.
Table1D ReadTable1D(const TomlTable& t, const TomlDocument& doc, const std::string& x_name,
                    const std::string& y_name, NumberRule y_rule = NumberRule::kFinite,
                    double y_scale = 1.0) {
  ColumnSource src(t, doc);
  const Column x = src.Get(x_name);
  const Table1D table = MakeTable(x, src.Get(y_name, y_rule), y_scale);
  src.RejectUnknownColumns();
  return table;
}

Eigen::Vector3d ReadVector3(const TomlTable& t, const std::string& key,
                            const Eigen::Vector3d& fallback) {
  if (!t.Has(key)) return fallback;
  const std::vector<double> v = t.NumberArray(key);
  if (v.size() != 3)
    throw t.Error(key, "expected 3 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d ReadVector3(const TomlTable& t, const std::string& key) {
  if (!t.Has(key)) t.NumberArray(key);  // throws "missing required key"
  return ReadVector3(t, key, Eigen::Vector3d::Zero());
}

// Symmetric positive definite (or semi-definite) inertia tensor that
// satisfies the triangle inequality of a rigid body's principal moments.
void CheckInertia(const Eigen::Matrix3d& J, const InputLocation& at, bool allow_zero,
                  const std::string& when) {
  const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
  if (!J.isApprox(J.transpose(), 1e-12) && (J - J.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
    throw InputError(at, "inertia tensor" + when + " is not symmetric");
  const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J).eigenvalues();
  const std::string eig = Num(l(0)) + ", " + Num(l(1)) + ", " + Num(l(2)) + " kg m^2";
  const double tol = 1e-9 * scale;
  if (allow_zero ? l(0) < -tol : !(l(0) > tol))
    throw InputError(at, "inertia tensor" + when + " is not positive " +
                             (allow_zero ? "semi-definite" : "definite") + " (principal moments " +
                             eig + ")");
  if (l(0) + l(1) < l(2) - tol)
    throw InputError(at, "inertia tensor" + when +
                             " violates the triangle inequality of a rigid body (principal "
                             "moments " + eig + ")");
}

// ------------------------------------------------------------- sections

void ReadMass(const TomlTable& t, const TomlDocument& doc, MassPropertiesParams& m) {
  ColumnSource src(t, doc);
  const Column time = src.Get("time_s");
  const Column mass = src.Get("mass_kg", NumberRule::kPositive);
  const Column cg = src.Get("cg_station_m");
  const Column cg_y = src.GetOr("cg_y_m", time, 0.0);
  const Column cg_z = src.GetOr("cg_z_m", time, 0.0);
  const Column jxx = src.Get("Jxx_kg_m2", NumberRule::kPositive);
  const Column jyy = src.Get("Jyy_kg_m2", NumberRule::kPositive);
  const Column jzz = src.Get("Jzz_kg_m2", NumberRule::kPositive);
  const Column jxy = src.GetOr("Jxy_kg_m2", time, 0.0);
  const Column jxz = src.GetOr("Jxz_kg_m2", time, 0.0);
  const Column jyz = src.GetOr("Jyz_kg_m2", time, 0.0);
  for (const Column* c : {&mass, &cg, &cg_y, &cg_z, &jxx, &jyy, &jzz, &jxy, &jxz, &jyz})
    ColumnSource::SameLength(time, *c);
  src.RejectUnknownColumns();

  m.mass = MakeTable(time, mass);
  m.cg_station = MakeTable(time, cg);
  m.cg_y = MakeTable(time, cg_y);
  m.cg_z = MakeTable(time, cg_z);
  const size_t n = time.values.size();
  Eigen::MatrixXd inertia(static_cast<Eigen::Index>(n), 6);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Matrix3d J;
    J << jxx.values[i], jxy.values[i], jxz.values[i], jxy.values[i], jyy.values[i], jyz.values[i],
        jxz.values[i], jyz.values[i], jzz.values[i];
    CheckInertia(J, jxx.At(i), false, " at time_s = " + Num(time.values[i]));
    inertia.row(static_cast<Eigen::Index>(i)) << jxx.values[i], jyy.values[i], jzz.values[i],
        jxy.values[i], jxz.values[i], jyz.values[i];
  }
  m.inertia = TableVec(time.values, std::move(inertia), time.where, time.lines);
}

void ReadThrust(const TomlTable& t, const TomlDocument& doc, ThrustParams& p) {
  p.thrust = ReadTable1D(t, doc, "time_s", "thrust_N", NumberRule::kNonNegative);
  p.exit_area = t.Number("exit_area_m2", 0.0, NumberRule::kNonNegative);
  p.misalignment_pitch = t.Number("misalignment_pitch_deg", 0.0) * kDeg;
  p.misalignment_yaw = t.Number("misalignment_yaw_deg", 0.0) * kDeg;
}

// A per-axis value: `<base>_pitch_<unit>` / `<base>_yaw_<unit>`, each
// defaulting to `<base>_<unit>` (required when an axis value is absent).
std::pair<double, double> ReadAxisPair(const TomlTable& t, const std::string& base,
                                       const std::string& unit, NumberRule rule) {
  const std::string both = base + "_" + unit, pitch = base + "_pitch_" + unit,
                    yaw = base + "_yaw_" + unit;
  const bool has_pitch = t.Has(pitch), has_yaw = t.Has(yaw);
  double common = 0;
  if (!has_pitch || !has_yaw) common = t.Number(both, rule);
  return {has_pitch ? t.Number(pitch, rule) : common, has_yaw ? t.Number(yaw, rule) : common};
}

// The nozzle keys; `multi`: an element of [[nozzles]], whose pivot is
// `pivot_m = [station, y_B, z_B]` or (on the axis) `pivot_station_m`.
void ReadNozzle(const TomlTable& t, NozzleParams& n, bool multi = false) {
  if (multi && t.Has("pivot_m")) {
    if (t.Has("pivot_station_m"))
      throw t.Error("pivot_station_m", "give the pivot either as pivot_m = [station, y_B, z_B] or as "
                                       "pivot_station_m (on the axis), not both");
    const Eigen::Vector3d p = ReadVector3(t, "pivot_m");
    n.pivot_station = p.x();
    n.pivot_y = p.y();
    n.pivot_z = p.z();
  } else if (multi && !t.Has("pivot_station_m")) {
    ReadVector3(t, "pivot_m");  // throws "missing required key"
  } else {
    n.pivot_station = t.Number("pivot_station_m");
  }
  n.mass = t.Number("mass_kg", NumberRule::kNonNegative);
  n.cg_offset = t.Number("cg_offset_m");
  // inertia_cg_kg_m2: [Ixx, Iyy, Izz] (principal, N axes) or a 3 x 3 tensor.
  const InputLocation at = t.Where("inertia_cg_kg_m2");
  if (t.IsArrayOfArrays("inertia_cg_kg_m2")) {
    n.inertia_cg = t.NumberMatrix("inertia_cg_kg_m2", 3, 3);
  } else {
    const std::vector<double> d = t.NumberArray("inertia_cg_kg_m2");
    if (d.size() != 3)
      throw t.Error("inertia_cg_kg_m2", "expected [Ixx, Iyy, Izz] or a 3 x 3 tensor, got " +
                                            std::to_string(d.size()) + " numbers");
    n.inertia_cg = Eigen::Vector3d(d[0], d[1], d[2]).asDiagonal();
  }
  CheckInertia(n.inertia_cg, at, true, "");
  std::tie(n.stiffness_pitch, n.stiffness_yaw) =
      ReadAxisPair(t, "stiffness", "Nm_rad", NumberRule::kNonNegative);
  std::tie(n.damping_pitch, n.damping_yaw) =
      ReadAxisPair(t, "damping", "Nms_rad", NumberRule::kNonNegative);
  n.neutral_pitch = t.Number("neutral_pitch_deg", 0.0) * kDeg;
  n.neutral_yaw = t.Number("neutral_yaw_deg", 0.0) * kDeg;
  n.clamped = t.Bool("clamped", false);
}

void ReadPiston(const TomlTable& t, PistonParams& p) {
  p.anchor = ReadVector3(t, "anchor_m");
  p.attach = ReadVector3(t, "attach_m");
  if ((p.attach - p.anchor).norm() < 1e-6)
    throw t.Error("attach_m", "coincides with anchor_m: the actuator has no length");
  p.rod_stiffness = t.Number("rod_stiffness_N_m", NumberRule::kPositive);
  p.rod_damping = t.Number("rod_damping_Ns_m", 0.0, NumberRule::kNonNegative);
  const MotorParams motor_default;
  if (auto m = t.OptionalTable("motor")) {
    p.motor.rotor_inertia =
        m->Number("rotor_inertia_kg_m2", motor_default.rotor_inertia, NumberRule::kPositive);
    p.motor.screw_lead = m->Number("screw_lead_m", motor_default.screw_lead, NumberRule::kPositive);
    p.motor.gear_ratio = m->Number("gear_ratio", motor_default.gear_ratio, NumberRule::kPositive);
    p.motor.viscous = m->Number("viscous_Ns_m", motor_default.viscous, NumberRule::kNonNegative);
    p.motor.force_limit = m->Number("force_limit_N", kInfinity, NumberRule::kPositive);
  }
  const TomlTable loop = t.Table("loop");
  p.loop.position_gain = loop.Number("position_gain_1_s", NumberRule::kPositive);
  p.loop.rate_gain = loop.Number("rate_gain_Ns_m", NumberRule::kPositive);
  p.loop.integral_gain = loop.Number("integral_gain_1_s2", 0.0, NumberRule::kNonNegative);
  p.loop.rate_limit = loop.Number("rate_limit_m_s", kInfinity, NumberRule::kPositive);
  p.loop.stroke_limit = loop.Number("stroke_limit_m", kInfinity, NumberRule::kPositive);
}

// ------------------------------------------------------------- aero slices

// Where each key of each slice was written, so that the checks of
// SliceAerodynamics (models/slice_aerodynamics.h), which name
// "aero.slice[i].<key>", are reported at the file and line of the value.
using SliceLocations = std::vector<std::map<std::string, InputLocation>>;

// [[aero.slice]]: one table per slice, coefficient matrices with one row per
// Mach and one entry per angle of attack.
void ReadInlineSlices(const std::vector<TomlTable>& tables, std::vector<AeroSliceParams>& out,
                      SliceLocations& where) {
  for (const TomlTable& t : tables) {
    AeroSliceParams s;
    auto& loc = where.emplace_back();
    s.station = t.Number("station_m");
    loc["station_m"] = t.Where("station_m");
    s.length = t.Number("length_m", NumberRule::kPositive);
    loc["length_m"] = t.Where("length_m");
    s.reference_area = t.Number("reference_area_m2", NumberRule::kPositive);
    loc["reference_area_m2"] = t.Where("reference_area_m2");
    std::vector<int> mach_lines, alpha_lines;
    const std::vector<double> mach = t.NumberArray("mach", NumberRule::kNonNegative, &mach_lines);
    if (mach.empty()) throw t.Error("mach", "table is empty");
    CheckStrictlyIncreasing(mach, t.Where("mach"), mach_lines);
    std::vector<double> alpha = t.NumberArray("alpha_deg", NumberRule::kNonNegative, &alpha_lines);
    if (alpha.empty()) throw t.Error("alpha_deg", "table is empty");
    CheckStrictlyIncreasing(alpha, t.Where("alpha_deg"), alpha_lines);
    for (double& a : alpha) a *= kDeg;
    const int rows = static_cast<int>(mach.size()), cols = static_cast<int>(alpha.size());
    auto table = [&](const char* key, Table2D& dst) {
      Eigen::MatrixXd z;
      if (std::string(key) == "cm" && !t.Has("cm")) {
        z = Eigen::MatrixXd::Zero(rows, cols);  // default: no moment about the slice centre
      } else {
        z = t.NumberMatrix(key, rows, cols);
      }
      loc[key] = t.Where(key);
      dst = Table2D(mach, alpha, std::move(z), t.Where(key));
    };
    table("cn", s.cn);
    table("ca", s.ca);
    table("cm", s.cm);
    out.push_back(std::move(s));
  }
}

// [aero.slices] csv = "file.csv": one row per slice and grid point,
//   slice, station_m, length_m, reference_area_m2, mach, alpha_deg, cn, ca[, cm]
// slices numbered 1, 2, ... in order; within a slice Mach-major (every alpha
// of the first Mach, then of the next), the same alpha grid for every Mach.
void ReadCsvSlices(const TomlTable& t, const TomlDocument& doc, std::vector<AeroSliceParams>& out,
                   SliceLocations& where) {
  if (!t.Has("csv")) throw t.Error("csv", "missing required key");
  ColumnSource src(t, doc);
  const Column id = src.Get("slice", NumberRule::kPositive);
  const Column station = src.Get("station_m");
  const Column length = src.Get("length_m", NumberRule::kPositive);
  const Column area = src.Get("reference_area_m2", NumberRule::kPositive);
  const Column mach = src.Get("mach", NumberRule::kNonNegative);
  const Column alpha = src.Get("alpha_deg", NumberRule::kNonNegative);
  const Column cn = src.Get("cn");
  const Column ca = src.Get("ca");
  const Column cm = src.GetOr("cm", id, 0.0);
  src.RejectUnknownColumns();
  const size_t rows = id.values.size();
  size_t r = 0;
  while (r < rows) {
    const int expected = static_cast<int>(out.size()) + 1;
    if (id.values[r] != expected)
      throw InputError(id.At(r), "expected slice " + std::to_string(expected) +
                                     " (slices numbered 1, 2, ... in order, rows of a slice together), got " +
                                     Num(id.values[r]));
    size_t end = r;
    while (end < rows && id.values[end] == expected) ++end;
    // The alpha grid: the rows of the first Mach.
    size_t n_alpha = 0;
    while (r + n_alpha < end && mach.values[r + n_alpha] == mach.values[r]) ++n_alpha;
    std::vector<double> alpha_grid(alpha.values.begin() + r, alpha.values.begin() + r + n_alpha);
    std::vector<int> alpha_lines(alpha.lines.begin() + r, alpha.lines.begin() + r + n_alpha);
    CheckStrictlyIncreasing(alpha_grid, alpha.where, alpha_lines);
    if ((end - r) % n_alpha != 0)
      throw InputError(id.At(end - 1), "slice " + std::to_string(expected) + " has " +
                                           std::to_string(end - r) + " rows, not a whole number of Mach blocks of " +
                                           std::to_string(n_alpha) + " angles of attack");
    const size_t n_mach = (end - r) / n_alpha;
    std::vector<double> mach_grid;
    Eigen::MatrixXd zn(n_mach, n_alpha), za(n_mach, n_alpha), zm(n_mach, n_alpha);
    for (size_t k = r; k < end; ++k) {
      const size_t m = (k - r) / n_alpha, j = (k - r) % n_alpha;
      for (const Column* c : {&station, &length, &area})
        if (c->values[k] != c->values[r])
          throw InputError(c->At(k), "differs within slice " + std::to_string(expected) + ": " +
                                         Num(c->values[k]) + " here, " + Num(c->values[r]) + " on line " +
                                         std::to_string(c->lines[r]));
      if (j == 0) {
        if (!mach_grid.empty() && !(mach.values[k] > mach_grid.back()))
          throw InputError(mach.At(k), "Mach blocks of slice " + std::to_string(expected) +
                                           " must be strictly increasing, got " + Num(mach.values[k]) +
                                           " after " + Num(mach_grid.back()));
        mach_grid.push_back(mach.values[k]);
      } else if (mach.values[k] != mach_grid.back()) {
        throw InputError(mach.At(k), "expected Mach " + Num(mach_grid.back()) + " (" +
                                         std::to_string(n_alpha) + " angles of attack per Mach), got " +
                                         Num(mach.values[k]));
      }
      if (alpha.values[k] != alpha_grid[j])
        throw InputError(alpha.At(k), "expected " + Num(alpha_grid[j]) +
                                          " (the angles of attack of the slice's first Mach), got " +
                                          Num(alpha.values[k]));
      zn(m, j) = cn.values[k];
      za(m, j) = ca.values[k];
      zm(m, j) = cm.values[k];
    }
    for (double& a : alpha_grid) a *= kDeg;
    AeroSliceParams s;
    s.station = station.values[r];
    s.length = length.values[r];
    s.reference_area = area.values[r];
    s.cn = Table2D(mach_grid, alpha_grid, zn, cn.At(r));
    s.ca = Table2D(mach_grid, alpha_grid, za, ca.At(r));
    s.cm = Table2D(mach_grid, alpha_grid, zm, cm.At(r));
    auto& loc = where.emplace_back();
    loc["station_m"] = station.At(r);
    loc["length_m"] = length.At(r);
    loc["reference_area_m2"] = area.At(r);
    loc["cn"] = cn.At(r);
    loc["ca"] = ca.At(r);
    loc["cm"] = cm.At(r);
    out.push_back(std::move(s));
    r = end;
  }
}

void ReadSlices(const TomlTable& t, const TomlDocument& doc, AeroParams& a) {
  const std::vector<TomlTable> inline_slices = t.TableArray("slice");
  const std::optional<TomlTable> csv = t.OptionalTable("slices");
  if (!inline_slices.empty() && csv)
    throw csv->Error("", "give the slices either as [[aero.slice]] tables or in aero.slices.csv, not both");
  SliceLocations where;
  std::vector<AeroSliceParams> slices;
  if (csv) ReadCsvSlices(*csv, doc, slices, where);
  ReadInlineSlices(inline_slices, slices, where);
  // The plant's checks (stations increasing, tables vanishing at zero
  // incidence...), reported where the value was written.
  try {
    a.slices = SliceAerodynamics(std::move(slices), doc.file()).slices();
  } catch (const InputError& e) {
    const std::string& key = e.where().key;
    const size_t open = key.find('['), close = key.find("].");
    if (key.rfind("aero.slice[", 0) == 0 && close != std::string::npos) {
      const size_t i = std::stoul(key.substr(open + 1, close - open - 1));
      const auto it = where.at(i).find(key.substr(close + 2));
      if (it != where[i].end()) throw InputError(it->second, e.problem());
    }
    throw;
  }
}

void ReadAero(const TomlTable& t, const TomlDocument& doc, AeroParams& a) {
  a.enabled = t.Bool("enabled", true);
  a.reference_area = t.Number("reference_area_m2", a.enabled ? NumberRule::kPositive
                                                             : NumberRule::kNonNegative);
  ReadSlices(t, doc, a);
  // Whole-vehicle tables: required without slices; with slices optional
  // (then kept for reference; the plant uses the slices).
  if (a.slices.empty() || t.Has("csv") || t.Has("mach")) {
    ColumnSource src(t, doc);
    const Column mach = src.Get("mach", NumberRule::kNonNegative);
    a.cn_alpha = MakeTable(mach, src.Get("cn_alpha_1_rad"));
    a.ca = MakeTable(mach, src.Get("ca"));
    a.cp_station = MakeTable(mach, src.Get("cp_station_m"));
    src.RejectUnknownColumns();
  }
}

TransferFunction ReadTf(const TomlTable& t) {
  return {t.NumberArray("num"), t.NumberArray("den")};
}

// A stage's numbers: each key's value in the stage's table, or its column
// in the stage's optional `schedule` table (`time_s` and one array per
// scheduled key, in the same units as the key), interpolated in flight time.
class StageNumbers {
 public:
  explicit StageNumbers(const TomlTable& stage) : stage_(stage), schedule_(stage.OptionalTable("schedule")) {
    if (schedule_) time_ = schedule_->NumberArray("time_s", NumberRule::kFinite, &time_lines_);
  }

  const std::optional<TomlTable>& schedule() const { return schedule_; }

  Table1D Get(const std::string& key, NumberRule rule, double scale = 1.0,
              std::optional<double> fallback = std::nullopt) {
    if (schedule_ && schedule_->Has(key)) {
      if (stage_.Has(key))
        throw stage_.Error(key, "is also scheduled, on line " +
                                    std::to_string(schedule_->Where(key).line.value_or(0)) +
                                    "; give it either as a number or in the schedule");
      std::vector<int> lines;
      std::vector<double> v = schedule_->NumberArray(key, rule, &lines);
      if (v.size() != time_.size())
        throw schedule_->Error(key, "has " + std::to_string(v.size()) + " values but time_s has " +
                                        std::to_string(time_.size()));
      for (double& e : v) e *= scale;
      ++scheduled_;
      return Table1D(time_, std::move(v), schedule_->Where("time_s"), time_lines_);
    }
    const double v = fallback ? stage_.Number(key, *fallback, rule) : stage_.Number(key, rule);
    return Table1D::Constant(scale * v);
  }

  // A schedule that schedules nothing is a mistake (a misspelt key is
  // reported by the document's unknown-key check).
  void Finish() const {
    if (schedule_ && scheduled_ == 0)
      throw schedule_->Error("time_s", "the schedule gives no number of this stage in flight time");
  }

 private:
  const TomlTable& stage_;
  std::optional<TomlTable> schedule_;
  std::vector<double> time_;
  std::vector<int> time_lines_;
  int scheduled_ = 0;
};

GncStage ReadFixedStage(const TomlTable& t) {
  if (t.Has("schedule"))
    throw t.Error("schedule", "a stage given by num and den cannot be scheduled; give its numbers "
                              "(type \"pd\", \"pid\", \"gain\" or a filter type) and schedule those");
  GncStage stage;
  stage.fixed = ReadTf(t);
  return stage;
}

GncStage ReadControllerStage(const TomlTable& t, const std::string& type) {
  StageNumbers n(t);
  GncStage stage;
  // The keys are read one statement each, in the order the schema lists
  // them: the first missing one is the one reported, whatever the
  // compiler's order of evaluating function arguments.
  if (type == "gain") {
    stage.kind = GncStage::Kind::kGain;
    stage.numbers.push_back(n.Get("kp", NumberRule::kFinite));
  } else {
    stage.kind = type == "pd" ? GncStage::Kind::kPd : GncStage::Kind::kPid;
    stage.numbers.push_back(n.Get("kp", NumberRule::kFinite));
    if (type == "pid") stage.numbers.push_back(n.Get("ki_1_s", NumberRule::kFinite));
    const Table1D& kd = stage.numbers.emplace_back(n.Get("kd_s", NumberRule::kFinite));
    // The derivative's filter may be left out only without a derivative (a
    // derivative alone is improper): with kd given, a missing tau is the
    // missing key it is (and a misspelt header is pointed at).
    const bool no_derivative = kd.size() == 1 && kd.y().front() == 0.0;
    stage.numbers.push_back(no_derivative ? n.Get("tau_filter_s", NumberRule::kNonNegative, 1.0, 0.0)
                                          : n.Get("tau_filter_s", NumberRule::kNonNegative));
  }
  n.Finish();
  return stage;
}

GncStage ReadFilterStage(const TomlTable& f, const std::string& type) {
  StageNumbers n(f);
  GncStage stage;
  if (type == "notch") {
    stage.kind = GncStage::Kind::kNotch;
    stage.numbers.push_back(n.Get("freq_hz", NumberRule::kPositive, kTwoPi));
    stage.numbers.push_back(n.Get("zeta_num", NumberRule::kNonNegative));
    stage.numbers.push_back(n.Get("zeta_den", NumberRule::kPositive));
  } else if (type == "lowpass2") {
    stage.kind = GncStage::Kind::kLowPass2;
    stage.numbers.push_back(n.Get("freq_hz", NumberRule::kPositive, kTwoPi));
    stage.numbers.push_back(n.Get("zeta", NumberRule::kPositive));
  } else if (type == "lag") {
    stage.kind = GncStage::Kind::kLag;
    stage.numbers.push_back(n.Get("tau_s", NumberRule::kPositive));
  } else {
    stage.kind = GncStage::Kind::kSecondOrder;
    stage.numbers.push_back(n.Get("num_freq_hz", NumberRule::kPositive, kTwoPi));
    stage.numbers.push_back(n.Get("num_zeta", NumberRule::kNonNegative));
    stage.numbers.push_back(n.Get("den_freq_hz", NumberRule::kPositive, kTwoPi));
    stage.numbers.push_back(n.Get("den_zeta", NumberRule::kPositive));
  }
  n.Finish();
  return stage;
}

GncChannel ReadChannel(const TomlTable& t) {
  const std::string type = t.Choice("type", {"gain", "pd", "pid", "tf"}, "pd");
  std::vector<GncStage> stages;
  stages.push_back(type == "tf" ? ReadFixedStage(t) : ReadControllerStage(t, type));
  // Numbers no builder accepts (a PD's derivative without its filter) are
  // reported at the stage, each filter's at its own table.
  stages.back().CheckAtKnots(t.Where());
  GncChannel(stages).CheckedOrder(t.Where());  // the controller alone must be proper
  for (const TomlTable& f : t.TableArray("filter")) {
    const std::string ftype = f.Choice("type", {"notch", "lowpass2", "lag", "second_order", "tf"}, "");
    stages.push_back(ftype == "tf" ? ReadFixedStage(f) : ReadFilterStage(f, ftype));
    stages.back().CheckAtKnots(f.Where());
  }
  GncChannel channel(std::move(stages));
  channel.CheckedOrder(t.Where());  // improper, degenerate or a changing order: reported at the channel
  return channel;
}

void ReadGnc(const TomlTable& t, const TomlDocument& doc, GncParams& g, int num_nozzles) {
  g.enabled = t.Bool("enabled", true);
  if (auto c = t.OptionalTable("pitch")) g.pitch = ReadChannel(*c);
  if (auto c = t.OptionalTable("yaw")) g.yaw = ReadChannel(*c);
  if (auto c = t.OptionalTable("roll")) g.roll = ReadChannel(*c);
  if (t.Has("mixing_m_rad") && num_nozzles > 1) {
    g.mixing = t.NumberMatrix("mixing_m_rad");
    if (g.mixing.rows() != 2 * num_nozzles || g.mixing.cols() != 3)
      throw t.Error("mixing_m_rad", "expected " + std::to_string(2 * num_nozzles) + " rows (piston1, piston2 of " +
                                        std::to_string(num_nozzles) +
                                        " nozzles) of 3 entries (pitch, yaw, roll), got " +
                                        std::to_string(g.mixing.rows()) + " x " + std::to_string(g.mixing.cols()));
  } else if (t.Has("mixing_m_rad")) {
    g.mixing = t.NumberMatrix("mixing_m_rad", 2, -1);
    if (g.mixing.cols() != 2 && g.mixing.cols() != 3)
      throw t.Error("mixing_m_rad", "expected 2 rows (pistons) of 2 or 3 entries (pitch, yaw[, roll]), got " +
                                        std::to_string(g.mixing.cols()) + " entries");
  }
  if (auto p = t.OptionalTable("pitch_programme"))
    g.pitch_programme = ReadTable1D(*p, doc, "time_s", "pitch_deg", NumberRule::kFinite, kDeg);
  if (auto p = t.OptionalTable("yaw_programme"))
    g.yaw_programme = ReadTable1D(*p, doc, "time_s", "yaw_deg", NumberRule::kFinite, kDeg);
  if (auto p = t.OptionalTable("roll_programme"))
    g.roll_programme = ReadTable1D(*p, doc, "time_s", "roll_deg", NumberRule::kFinite, kDeg);
}

void ReadEarth(const TomlTable& t, EarthParams& e) {
  const EarthParams d;
  e.mu = t.Number("mu_m3_s2", d.mu, NumberRule::kPositive);
  e.radius = t.Number("radius_m", d.radius, NumberRule::kPositive);
  e.gravity = t.Bool("gravity", d.gravity);
  e.gravity_gradient = t.Bool("gravity_gradient", d.gravity_gradient);
}

void ReadEnvironment(const TomlTable& t, const TomlDocument& doc, EnvironmentParams& env) {
  if (auto a = t.OptionalTable("atmosphere")) {
    const std::string model = a->Choice("model", {"us1976", "table"}, "us1976");
    if (model == "table") {
      ColumnSource src(*a, doc);
      const Column z = src.Get("altitude_m");
      const Column T = src.Get("temperature_K", NumberRule::kPositive);
      const Column p = src.Get("pressure_Pa", NumberRule::kPositive);
      const Column rho = src.Get("density_kg_m3", NumberRule::kPositive);
      for (const Column* c : {&T, &p, &rho}) ColumnSource::SameLength(z, *c);
      src.RejectUnknownColumns();
      env.atmosphere = Atmosphere::FromTable(z.values, T.values, p.values, rho.values, z.where, z.lines);
    }
  }
  if (auto w = t.OptionalTable("wind")) {
    ColumnSource src(*w, doc);
    const Column z = src.Get("altitude_m");
    const Column v = src.Get("speed_m_s", NumberRule::kNonNegative);
    const Column dir = src.Get("direction_deg");
    ColumnSource::SameLength(z, v);
    ColumnSource::SameLength(z, dir);
    src.RejectUnknownColumns();
    env.wind = WindField(z.values, v.values, dir.values, z.where, z.lines);
  }
  if (auto g = t.OptionalTable("gust")) {
    GustParams gust;
    gust.amplitude_m_s = g->Number("amplitude_m_s", NumberRule::kNonNegative);
    gust.center_altitude_m = g->Number("center_altitude_m");
    gust.thickness_m = g->Number("thickness_m", NumberRule::kPositive);
    gust.direction_deg = g->Number("direction_deg");
    env.wind.SetGust(gust, g->Where());
  }
}

bool IsLowercaseIdentifier(const std::string& s) {
  if (s.empty() || !(s[0] >= 'a' && s[0] <= 'z')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

// [[nozzles]]: one table per gimballed motor, each with its name, the
// [nozzle] keys (pivot as pivot_m or pivot_station_m) and the subtables
// thrust, piston1, piston2 (the keys of [thrust], [pistonN]).
std::vector<NozzleAssemblyParams> ReadNozzles(const std::vector<TomlTable>& tables, const TomlDocument& doc) {
  std::vector<NozzleAssemblyParams> out;
  std::vector<InputLocation> pivot_at;
  for (std::size_t k = 0; k < tables.size(); ++k) {
    const TomlTable& t = tables[k];
    NozzleAssemblyParams a;
    a.name = t.String("name");
    if (!IsLowercaseIdentifier(a.name))
      throw t.Error("name", "'" + a.name +
                                "' is not a lowercase identifier (a letter, then letters, digits or _), e.g. core, booster1");
    // A nozzle's name prefixes its signals, so it must not be one of the
    // plant's own blocks ("gnc" would make gnc.piston_cmd, the group of all
    // piston commands, that nozzle's pair).
    static const std::vector<std::string> kPlantBlocks = {"aero", "body", "gnc",  "gyro2", "imu",
                                                           "load", "mode", "nozzle", "thrust", "wind"};
    const bool numbered_block = [&] {
      for (const std::string prefix : {"piston", "slice"})
        if (a.name.size() > prefix.size() && a.name.rfind(prefix, 0) == 0 &&
            a.name.find_first_not_of("0123456789", prefix.size()) == std::string::npos)
          return true;
      return false;
    }();
    if (numbered_block || std::find(kPlantBlocks.begin(), kPlantBlocks.end(), a.name) != kPlantBlocks.end())
      throw t.Error("name", "'" + a.name +
                                "' is a block of the plant's signals (aero, body, gnc, gyro2, imu, load, mode, "
                                "nozzle, thrust, wind, pistonN, sliceNN); choose another name");
    for (std::size_t j = 0; j < out.size(); ++j)
      if (out[j].name == a.name)
        throw t.Error("name", "duplicate nozzle name '" + a.name + "' (also nozzles[" + std::to_string(j) + "])");
    ReadNozzle(t, a.nozzle, true);
    const Eigen::Vector3d p(a.nozzle.pivot_station, a.nozzle.pivot_y, a.nozzle.pivot_z);
    for (std::size_t j = 0; j < out.size(); ++j) {
      const Eigen::Vector3d q(out[j].nozzle.pivot_station, out[j].nozzle.pivot_y, out[j].nozzle.pivot_z);
      if ((p - q).norm() < 1e-6)
        throw t.Error(t.Has("pivot_m") ? "pivot_m" : "pivot_station_m",
                      "coincides with the pivot of nozzles[" + std::to_string(j) + "] ('" + out[j].name + "')");
    }
    ReadThrust(t.Table("thrust"), doc, a.thrust);
    ReadPiston(t.Table("piston1"), a.pistons[0]);
    ReadPiston(t.Table("piston2"), a.pistons[1]);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

namespace {

// The vehicle alone: the application's sections (the analysis request
// [analysis], app/analysis_request.h; the criteria [criteria],
// app/case_criteria.h; the campaigns [sweep] and [montecarlo],
// app/case_file.h) are left to their readers, unchecked here.
TomlDocument LoadVehicleDocument(const std::filesystem::path& toml, const std::string& display_name = {}) {
  TomlDocument doc = TomlDocument::Load(toml, display_name);
  for (const char* section : {"analysis", "criteria", "sweep", "montecarlo"}) doc.root().SkipSection(section);
  return doc;
}

}  // namespace

VehicleCase ReadCaseFile(const std::filesystem::path& toml, const std::string& display_name) {
  return ReadCaseDocument(LoadVehicleDocument(toml, display_name), toml.stem().string());
}

VehicleCase ReadCaseDocument(const TomlDocument& doc, const std::string& default_name) {
  const TomlTable root = doc.root();
  VehicleCase c;
  c.source_file = doc.file();
  c.name = default_name;
  if (auto meta = root.OptionalTable("case")) {
    c.name = meta->String("name", c.name);
    meta->String("description", "");
  }
  ReadMass(root.Table("mass"), doc, c.mass);
  // One nozzle ([nozzle], [thrust], [piston1], [piston2]) or several
  // ([[nozzles]]), not both.
  const std::vector<TomlTable> nozzles = root.TableArray("nozzles");
  if (!nozzles.empty()) {
    for (const char* single : {"nozzle", "thrust", "piston1", "piston2"})
      if (root.Has(single))
        throw root.Error(single, std::string("[") + single + "] is the single-nozzle form; with [[nozzles]] give it "
                                 "inside each nozzle (nozzles.thrust, nozzles.piston1, ...), not both");
    c.nozzles = ReadNozzles(nozzles, doc);
  } else {
    ReadThrust(root.Table("thrust"), doc, c.thrust);
    ReadNozzle(root.Table("nozzle"), c.nozzle);
    ReadPiston(root.Table("piston1"), c.pistons[0]);
    ReadPiston(root.Table("piston2"), c.pistons[1]);
  }
  ReadAero(root.Table("aero"), doc, c.aero);
  {
    const TomlTable imu = root.Table("imu");
    c.imu.station = imu.Number("station_m");
    c.imu.gyro2_station = imu.Number("gyro2_station_m", c.imu.gyro2_station);
  }
  if (auto m = root.OptionalTable("model")) {
    const std::string f = m->Choice("formulation", {"schur", "dense"}, "schur");
    c.model.formulation = f == "dense" ? ModelParams::Formulation::kDense : ModelParams::Formulation::kSchur;
  }
  if (auto g = root.OptionalTable("gnc"))
    ReadGnc(*g, doc, c.gnc, c.nozzles.empty() ? 1 : static_cast<int>(c.nozzles.size()));
  if (auto e = root.OptionalTable("earth")) ReadEarth(*e, c.earth);
  if (auto e = root.OptionalTable("environment")) ReadEnvironment(*e, doc, c.environment);
  if (auto l = root.OptionalTable("launch")) {
    c.launch.site_altitude = l->Number("site_altitude_m", 0.0);
    c.launch.azimuth = l->Number("azimuth_deg", 0.0) * kDeg;
  }
  if (auto s = root.OptionalTable("initial")) {
    c.initial.time = s->Number("time_s", 0.0);
    c.initial.position = ReadVector3(*s, "position_m", Eigen::Vector3d::Zero());
    c.initial.velocity = ReadVector3(*s, "velocity_m_s", Eigen::Vector3d::Zero());
    c.initial.pitch = s->Number("pitch_deg", 0.0) * kDeg;
    c.initial.yaw = s->Number("yaw_deg", 0.0) * kDeg;
    c.initial.roll = s->Number("roll_deg", 0.0) * kDeg;
    c.initial.body_rate = ReadVector3(*s, "body_rate_rad_s", Eigen::Vector3d::Zero());
  }
  if (auto m = root.OptionalTable("modes"))
    c.modes = std::make_shared<const ModalData>(ReadModalSection(*m, doc));
  doc.RejectUnknownKeys();
  return c;
}

void CheckSignalNames(const std::vector<SignalNameUse>& names, const SignalRegistry& registry) {
  for (const auto& use : names) {
    try {
      if (use.injected_as.empty())
        registry.Resolve(use.name);
      else
        registry.ResolveInjectable(use.name, use.injected_as);
    } catch (const InputError& e) {
      throw InputError(use.where, e.problem());
    }
  }
}

VehicleCase LoadCase(const std::filesystem::path& toml) {
  return LoadCaseDocument(LoadVehicleDocument(toml), toml.stem().string());
}

VehicleCase LoadCaseDocument(const TomlDocument& doc, const std::string& default_name,
                             const std::vector<SignalNameUse>& signal_names) {
  VehicleCase vehicle = ReadCaseDocument(doc, default_name);
  // The plant validates what it needs and registers the signals the names
  // must refer to. Its messages name the parameter; add the case file.
  std::optional<LaunchVehiclePlant> plant;
  try {
    plant.emplace(vehicle);
  } catch (const InputError& e) {
    if (!e.where().file.empty()) throw;
    InputLocation at = e.where();
    at.file = vehicle.source_file;
    throw InputError(at, e.problem());
  }
  CheckSignalNames(signal_names, plant->signals());
  return vehicle;
}

}  // namespace lvlin
