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

// The reader of one punch file, card by card (ReadPunchEigenvectors): the
// state a card may change, and one step per kind of card.
class PunchReader {
 public:
  explicit PunchReader(PunchFile& out) : out_(out), fname_(out.file) {}

  // One card, line `line_no` (1-based), CR already dropped.
  void Card(const std::string& card, int line_no) {
    if (Trim(card).empty()) return;
    if (card[0] == '$') {
      RequireContinuationDone(line_no);
      HeaderCard(card, line_no);
      return;
    }
    if (block_ != BlockKind::kEigenvector) return;
    if (current_ == nullptr)
      throw InputError({fname_, line_no, "$EIGENVALUE"},
                       "eigenvector data before its '$EIGENVALUE = ... MODE = n' header");
    if (Upper(Columns(card, 1, 6)) == "-CONT-")
      ContinuationCard(card, line_no);
    else
      GridCard(card, line_no);
  }

  // After the last card (`line_no` one past it): no grid line left without
  // its -CONT- line, and at least one eigenvector.
  void Finish(int line_no) {
    RequireContinuationDone(line_no);
    if (out_.eigenvectors.empty())
      throw InputError({fname_, std::nullopt, "$EIGENVECTOR"}, "no real eigenvector in the file");
  }

 private:
  // A G grid line's R1 R2 R3 follow on its -CONT- line, before any other card.
  void RequireContinuationDone(int line_no) const {
    if (pending_grid_ != 0)
      throw InputError({fname_, pending_line_, "GRID " + std::to_string(pending_grid_)},
                       "grid line without its -CONT- line (R1 R2 R3) before line " + std::to_string(line_no));
  }

  // The 18-column number field starting at column `first`: component `comp`
  // of `grid`.
  double Value(const std::string& card, int line_no, int grid, int comp, std::size_t first) const {
    const std::string_view field = Columns(card, first, 18);
    const std::string key = "GRID " + std::to_string(grid) + " " + kComponentNames[comp];
    double v = 0;
    if (!ParseDouble(field, v))
      throw InputError({fname_, line_no, key},
                       "not a number (" + ColumnRange(first, 18) + "): '" + std::string(Trim(field)) + "'");
    // Numbers are right-justified: a line ending inside a field lost digits.
    if (card.size() < first + 18 - 1)
      throw InputError({fname_, line_no, key},
                       "the line ends at column " + std::to_string(card.size()) + ", inside this field (" +
                           ColumnRange(first, 18) + "): truncated record");
    return v;
  }

  // A '$' card: titles, the start of a block, or an eigenvector's header.
  void HeaderCard(const std::string& card, int line_no) {
    const std::string head = Upper(Trim(card.substr(0, std::min<std::size_t>(card.size(), 72))));
    if (head.rfind("$TITLE", 0) == 0) {
      title_ = std::string(HeaderValue(card));
      block_ = BlockKind::kNone;
      current_ = nullptr;
    } else if (head.rfind("$SUBTITLE", 0) == 0) {
      subtitle_ = std::string(HeaderValue(card));
    } else if (head.rfind("$LABEL", 0) == 0) {
      label_ = std::string(HeaderValue(card));
    } else if (head.rfind("$EIGENVALUE", 0) == 0) {
      if (block_ == BlockKind::kEigenvector) EigenvalueCard(head, line_no);  // else e.g. modal element output
    } else if (head.find('=') != std::string::npos) {
      // $SUBCASE ID, $ELEMENT TYPE, ...: nothing lvlin needs.
    } else if (head.rfind("$REAL OUTPUT", 0) == 0) {
      complex_output_ = false;
    } else if (head.rfind("$REAL-IMAGINARY", 0) == 0 || head.rfind("$MAGNITUDE-PHASE", 0) == 0) {
      complex_output_ = true;
    } else if (head.rfind("$EIGENVECTOR", 0) == 0) {
      block_ = BlockKind::kEigenvector;
      current_ = nullptr;
    } else {
      block_ = BlockKind::kOther;  // $DISPLACEMENTS, $ELEMENT FORCES, ...
      current_ = nullptr;
    }
  }

  // "$EIGENVALUE = <lambda>  MODE = <n>" in an eigenvector block (`head`
  // upper-cased): starts the eigenvector of mode n.
  void EigenvalueCard(const std::string& head, int line_no) {
    if (complex_output_)
      throw InputError({fname_, line_no, "$EIGENVECTOR"},
                       "complex eigenvectors are not supported (real SOL 103 output only)");
    const auto mode_pos = head.find("MODE");
    const auto eq = head.find('=');
    if (mode_pos == std::string::npos || eq == std::string::npos || eq > mode_pos)
      throw InputError({fname_, line_no, "$EIGENVALUE"}, "expected '$EIGENVALUE = <lambda>  MODE = <n>'");
    double lambda = 0;
    const std::string_view lam_text = Trim(std::string_view(head).substr(eq + 1, mode_pos - eq - 1));
    if (!ParseDouble(lam_text, lambda))
      throw InputError({fname_, line_no, "$EIGENVALUE"}, "not a number: '" + std::string(lam_text) + "'");
    const auto eq2 = head.find('=', mode_pos);
    int mode = 0;
    const std::string_view mode_text =
        eq2 == std::string::npos ? std::string_view{} : Trim(std::string_view(head).substr(eq2 + 1));
    if (!ParseInt(mode_text, mode))
      throw InputError({fname_, line_no, "MODE"}, "not an integer: '" + std::string(mode_text) + "'");
    if (!modes_seen_.insert(mode).second)
      throw InputError({fname_, line_no, "MODE " + std::to_string(mode)}, "eigenvector given twice");
    if (out_.eigenvectors.empty()) {
      out_.title = title_;
      out_.subtitle = subtitle_;
      out_.label = label_;
    }
    out_.eigenvectors.push_back(PunchEigenvector{mode, lambda, line_no, {}});
    current_ = &out_.eigenvectors.back();
  }

  // "-CONT-" and R1 R2 R3 of the grid on the card before.
  void ContinuationCard(const std::string& card, int line_no) {
    if (pending_grid_ == 0)
      throw InputError({fname_, line_no, "-CONT-"}, "continuation line without a grid line before it");
    auto& rec = current_->grids[pending_grid_];
    for (int k = 0; k < 3; ++k) rec.values[3 + k] = Value(card, line_no, pending_grid_, 3 + k, 19 + 18 * k);
    pending_grid_ = 0;
  }

  // A grid line: id (columns 1-10), type G (T1 T2 T3, then a -CONT- line)
  // or S (a scalar point, one value).
  void GridCard(const std::string& card, int line_no) {
    RequireContinuationDone(line_no);
    int grid = 0;
    const std::string_view grid_text = Columns(card, 1, 10);
    if (!ParseInt(grid_text, grid) || grid <= 0)
      throw InputError({fname_, line_no, "GRID"},
                       "not a grid id (columns 1-10): '" + std::string(Trim(grid_text)) + "'");
    if (current_->grids.count(grid))
      throw InputError({fname_, line_no, "GRID " + std::to_string(grid)},
                       "given twice in MODE " + std::to_string(current_->mode) + " (first on line " +
                           std::to_string(current_->grids[grid].line) + ")");
    const std::string type = Upper(Trim(Columns(card, 11, 8)));
    PunchGridRecord rec;
    rec.line = line_no;
    if (type == "S") {
      rec.values[0] = Value(card, line_no, grid, 0, 19);
      current_->grids[grid] = rec;
      return;
    }
    if (type != "G")
      throw InputError({fname_, line_no, "GRID " + std::to_string(grid)},
                       "point type (columns 11-18) must be G or S, got '" + type + "'");
    for (int k = 0; k < 3; ++k) rec.values[k] = Value(card, line_no, grid, k, 19 + 18 * k);
    current_->grids[grid] = rec;
    pending_grid_ = grid;
    pending_line_ = line_no;
  }

  PunchFile& out_;
  const std::string& fname_;
  BlockKind block_ = BlockKind::kNone;
  bool complex_output_ = false;
  std::string title_, subtitle_, label_;
  PunchEigenvector* current_ = nullptr;  // the eigenvector being read, in out_
  std::set<int> modes_seen_;
  int pending_grid_ = 0;  // grid whose -CONT- line is due, 0 if none
  int pending_line_ = 0;
};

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
  std::ifstream in(path);
  if (!in) throw InputError({out.file, std::nullopt, ""}, "cannot open punch file");
  PunchReader reader(out);
  int line_no = 0;
  for (std::string card; std::getline(in, card);) {
    ++line_no;
    if (!card.empty() && card.back() == '\r') card.pop_back();
    reader.Card(card, line_no);
  }
  reader.Finish(line_no + 1);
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
