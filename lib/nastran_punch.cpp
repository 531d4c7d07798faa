#include "lib/nastran_punch.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/parse_number.h"

namespace lvlin {
namespace {

constexpr const char* kComponentNames[6] = {"T1", "T2", "T3", "R1", "R2", "R3"};

std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

std::string Upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

// Columns [first, first + width) of an 80-column card (1-based `first`),
// blank beyond the end of the line.
std::string_view Columns(const std::string& card, std::size_t first, std::size_t width) {
  if (card.size() < first) return {};
  return std::string_view(card).substr(first - 1, width);
}

std::string ColumnRange(std::size_t first, std::size_t width) {
  return "columns " + std::to_string(first) + "-" + std::to_string(first + width - 1);
}

bool ParseInt(std::string_view text, int& value) {
  text = Trim(text);
  if (text.empty()) return false;
  double d = 0;
  if (!ParseDouble(text, d) || d != std::floor(d) || std::abs(d) > 2e9) return false;
  if (text.find_first_not_of("+-0123456789") != std::string_view::npos) return false;
  value = static_cast<int>(d);
  return true;
}

// Text after '=' of a "$KEY = value" header, trimmed.
std::string_view HeaderValue(const std::string& card) {
  const auto eq = card.find('=');
  if (eq == std::string::npos) return {};
  return Trim(Columns(card, eq + 2, 72 > eq + 1 ? 72 - (eq + 1) : 0));
}

enum class BlockKind { kNone, kEigenvector, kOther };

}  // namespace

std::optional<SignedComponent> ParseSignedComponent(std::string_view text) {
  std::string s = Upper(Trim(text));
  double sign = 1.0;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    sign = s[0] == '-' ? -1.0 : 1.0;
    s.erase(0, 1);
  }
  for (int c = 0; c < 6; ++c)
    if (s == kComponentNames[c]) return SignedComponent{c, sign};
  return std::nullopt;
}

PunchFile ReadPunchEigenvectors(const std::filesystem::path& path) {
  PunchFile out;
  out.file = path.string();
  const std::string& fname = out.file;
  std::ifstream in(path);
  if (!in) throw InputError({fname, std::nullopt, ""}, "cannot open punch file");

  BlockKind block = BlockKind::kNone;
  bool complex_output = false;
  std::string title, subtitle, label;
  PunchEigenvector* current = nullptr;
  std::set<int> modes_seen;
  std::string card;
  int pending_grid = 0;  // grid whose -CONT- line is due, 0 if none
  int pending_line = 0;

  auto require_cont_done = [&](int line_no) {
    if (pending_grid != 0)
      throw InputError({fname, pending_line, "GRID " + std::to_string(pending_grid)},
                       "grid line without its -CONT- line (R1 R2 R3) before line " +
                           std::to_string(line_no));
  };
  auto value = [&](const std::string& c, int line_no, int grid, int comp, std::size_t first) {
    const std::string_view field = Columns(c, first, 18);
    double v = 0;
    if (!ParseDouble(field, v))
      throw InputError({fname, line_no, "GRID " + std::to_string(grid) + " " + kComponentNames[comp]},
                       "not a number (" + ColumnRange(first, 18) + "): '" + std::string(Trim(field)) + "'");
    // Numbers are right-justified: a line ending inside a field lost digits.
    if (c.size() < first + 18 - 1)
      throw InputError({fname, line_no, "GRID " + std::to_string(grid) + " " + kComponentNames[comp]},
                       "the line ends at column " + std::to_string(c.size()) + ", inside this field (" +
                           ColumnRange(first, 18) + "): truncated record");
    return v;
  };

  int line_no = 0;
  for (; std::getline(in, card); ) {
    ++line_no;
    if (!card.empty() && card.back() == '\r') card.pop_back();
    if (Trim(card).empty()) continue;
    if (card[0] == '$') {
      require_cont_done(line_no);
      const std::string head = Upper(Trim(card.substr(0, std::min<std::size_t>(card.size(), 72))));
      if (head.rfind("$TITLE", 0) == 0) {
        title = std::string(HeaderValue(card));
        block = BlockKind::kNone;
        current = nullptr;
      } else if (head.rfind("$SUBTITLE", 0) == 0) {
        subtitle = std::string(HeaderValue(card));
      } else if (head.rfind("$LABEL", 0) == 0) {
        label = std::string(HeaderValue(card));
      } else if (head.rfind("$EIGENVALUE", 0) == 0) {
        if (block != BlockKind::kEigenvector) continue;  // e.g. modal element output
        if (complex_output)
          throw InputError({fname, line_no, "$EIGENVECTOR"},
                           "complex eigenvectors are not supported (real SOL 103 output only)");
        const auto mode_pos = head.find("MODE");
        const auto eq = head.find('=');
        if (mode_pos == std::string::npos || eq == std::string::npos || eq > mode_pos)
          throw InputError({fname, line_no, "$EIGENVALUE"},
                           "expected '$EIGENVALUE = <lambda>  MODE = <n>'");
        double lambda = 0;
        const std::string_view lam_text = Trim(std::string_view(head).substr(eq + 1, mode_pos - eq - 1));
        if (!ParseDouble(lam_text, lambda))
          throw InputError({fname, line_no, "$EIGENVALUE"},
                           "not a number: '" + std::string(lam_text) + "'");
        const auto eq2 = head.find('=', mode_pos);
        int mode = 0;
        const std::string_view mode_text =
            eq2 == std::string::npos ? std::string_view{} : Trim(std::string_view(head).substr(eq2 + 1));
        if (!ParseInt(mode_text, mode))
          throw InputError({fname, line_no, "MODE"}, "not an integer: '" + std::string(mode_text) + "'");
        if (!modes_seen.insert(mode).second)
          throw InputError({fname, line_no, "MODE " + std::to_string(mode)},
                           "eigenvector given twice");
        if (out.eigenvectors.empty()) {
          out.title = title;
          out.subtitle = subtitle;
          out.label = label;
        }
        out.eigenvectors.push_back(PunchEigenvector{mode, lambda, line_no, {}});
        current = &out.eigenvectors.back();
      } else if (head.find('=') != std::string::npos) {
        // $SUBCASE ID, $ELEMENT TYPE, ...: nothing lvlin needs.
      } else if (head.rfind("$REAL OUTPUT", 0) == 0) {
        complex_output = false;
      } else if (head.rfind("$REAL-IMAGINARY", 0) == 0 || head.rfind("$MAGNITUDE-PHASE", 0) == 0) {
        complex_output = true;
      } else if (head.rfind("$EIGENVECTOR", 0) == 0) {
        block = BlockKind::kEigenvector;
        current = nullptr;
      } else {
        block = BlockKind::kOther;  // $DISPLACEMENTS, $ELEMENT FORCES, ...
        current = nullptr;
      }
      continue;
    }
    if (block != BlockKind::kEigenvector) continue;
    if (current == nullptr)
      throw InputError({fname, line_no, "$EIGENVALUE"},
                       "eigenvector data before its '$EIGENVALUE = ... MODE = n' header");
    if (Upper(Columns(card, 1, 6)) == "-CONT-") {
      if (pending_grid == 0)
        throw InputError({fname, line_no, "-CONT-"}, "continuation line without a grid line before it");
      auto& rec = current->grids[pending_grid];
      for (int k = 0; k < 3; ++k) rec.values[3 + k] = value(card, line_no, pending_grid, 3 + k, 19 + 18 * k);
      pending_grid = 0;
      continue;
    }
    require_cont_done(line_no);
    int grid = 0;
    const std::string_view grid_text = Columns(card, 1, 10);
    if (!ParseInt(grid_text, grid) || grid <= 0)
      throw InputError({fname, line_no, "GRID"},
                       "not a grid id (columns 1-10): '" + std::string(Trim(grid_text)) + "'");
    if (current->grids.count(grid))
      throw InputError({fname, line_no, "GRID " + std::to_string(grid)},
                       "given twice in MODE " + std::to_string(current->mode) + " (first on line " +
                           std::to_string(current->grids[grid].line) + ")");
    const std::string type = Upper(Trim(Columns(card, 11, 8)));
    PunchGridRecord rec;
    rec.line = line_no;
    if (type == "S") {
      rec.values[0] = value(card, line_no, grid, 0, 19);
      current->grids[grid] = rec;
      continue;
    }
    if (type != "G")
      throw InputError({fname, line_no, "GRID " + std::to_string(grid)},
                       "point type (columns 11-18) must be G or S, got '" + type + "'");
    for (int k = 0; k < 3; ++k) rec.values[k] = value(card, line_no, grid, k, 19 + 18 * k);
    current->grids[grid] = rec;
    pending_grid = grid;
    pending_line = line_no;
  }
  require_cont_done(line_no + 1);
  if (out.eigenvectors.empty())
    throw InputError({fname, std::nullopt, "$EIGENVECTOR"}, "no real eigenvector in the file");
  return out;
}

ModalCondition ModalConditionFromPunch(const PunchFile& punch, double flight_time_s,
                                       const std::vector<std::string>& stations,
                                       const PunchMapping& mapping) {
  const std::string& fname = punch.file;
  const int n_file = static_cast<int>(punch.eigenvectors.size());
  if (mapping.expected_mode_count && *mapping.expected_mode_count != n_file)
    throw InputError({fname, std::nullopt, "MODE"},
                     "the file holds " + Counted(static_cast<std::size_t>(n_file), "eigenvector") + ", the case expects " +
                         std::to_string(*mapping.expected_mode_count));

  // Grid of every station.
  std::vector<int> grids;
  for (const auto& station : stations) {
    int grid = 0;
    for (const auto& [s, g] : mapping.station_grids)
      if (s == station) grid = g;
    if (grid == 0)
      throw InputError({fname, std::nullopt, station},
                       "station has no grid in the punch mapping (modes.punch.grids)");
    grids.push_back(grid);
  }

  std::vector<PunchModeSelection> selection = mapping.modes;
  if (selection.empty())
    for (const auto& ev : punch.eigenvectors) selection.push_back(PunchModeSelection{ev.mode, {}, {}, {}, 1.0});

  std::string held;
  for (const auto& ev : punch.eigenvectors) held += (held.empty() ? "" : " ") + std::to_string(ev.mode);

  ModalCondition cond;
  cond.flight_time_s = flight_time_s;
  cond.source = fname;
  int count[2] = {0, 0};
  const auto ns = static_cast<Eigen::Index>(stations.size());
  for (const auto& sel : selection) {
    const PunchEigenvector* ev = nullptr;
    for (const auto& e : punch.eigenvectors)
      if (e.mode == sel.mode) ev = &e;
    const std::string mode_key = "MODE " + std::to_string(sel.mode);
    if (ev == nullptr)
      throw InputError({fname, std::nullopt, mode_key}, "not in the file (it holds MODE " + held + ")");
    if (!(ev->eigenvalue > 0))
      throw InputError({fname, ev->header_line, "$EIGENVALUE"},
                       mode_key + ": must be positive for a bending mode, got " + FormatNumber(ev->eigenvalue, 6) +
                           " (leave rigid-body modes out of the selection)");
    std::vector<const PunchGridRecord*> recs;
    for (std::size_t s = 0; s < stations.size(); ++s) {
      const auto it = ev->grids.find(grids[s]);
      if (it == ev->grids.end())
        throw InputError({fname, ev->header_line, mode_key},
                         "grid " + std::to_string(grids[s]) + " (station " + stations[s] +
                             ") missing from this eigenvector");
      recs.push_back(&it->second);
    }
    auto shape = [&](const SignedComponent& c) {
      Eigen::VectorXd v(ns);
      for (Eigen::Index s = 0; s < ns; ++s) v(s) = c.sign * recs[static_cast<std::size_t>(s)]->values[c.component];
      return v;
    };
    BendingPlane plane;
    if (sel.plane) {
      plane = *sel.plane;
    } else {
      plane = shape(mapping.pitch.displacement).squaredNorm() >= shape(mapping.yaw.displacement).squaredNorm()
                  ? BendingPlane::kPitch
                  : BendingPlane::kYaw;
    }
    const PunchPlaneAxes& axes = plane == BendingPlane::kPitch ? mapping.pitch : mapping.yaw;
    BendingMode m;
    m.plane = plane;
    const int k = ++count[plane == BendingPlane::kPitch ? 0 : 1];
    m.name = sel.name.empty() ? std::string(BendingPlaneName(plane)) + std::to_string(k) : sel.name;
    m.omega_rad_s = std::sqrt(ev->eigenvalue);
    m.damping_ratio = sel.damping_ratio.value_or(mapping.damping_ratio);
    if (!(m.damping_ratio >= 0))
      throw InputError({fname, std::nullopt, mode_key},
                       "damping ratio must be non-negative, got " + FormatNumber(m.damping_ratio, 6));
    if (!(sel.generalized_mass_kg > 0))
      throw InputError({fname, std::nullopt, mode_key},
                       "generalised mass must be positive, got " + FormatNumber(sel.generalized_mass_kg, 6));
    m.input_generalized_mass_kg = sel.generalized_mass_kg;
    m.displacement = shape(axes.displacement);
    m.slope = shape(axes.slope);
    m.bending_moment.resize(0);
    NormalizeToUnitModalMass(m);
    cond.modes.push_back(std::move(m));
  }
  return cond;
}

ModalCondition ReadModalPunch(const std::filesystem::path& file, double flight_time_s,
                              const std::vector<std::string>& stations, const PunchMapping& mapping) {
  return ModalConditionFromPunch(ReadPunchEigenvectors(file), flight_time_s, stations, mapping);
}

}  // namespace lvlin
