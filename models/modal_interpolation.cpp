#include "models/modal_interpolation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "lib/format_number.h"
#include "lib/option_check.h"

namespace lvlin {
namespace {

// std::invalid_argument "<entry>: <Validate()>" for bad options.
void RequireValid(const MacOptions& options, const char* entry) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument(std::string(entry) + ": " + problem);
}

std::string Fixed3(double v) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(3);
  os << v;
  return os.str();
}

// Indices (into modes) of the modes of one plane, in list order.
std::vector<int> PlaneModes(const ModalCondition& c, BendingPlane plane) {
  std::vector<int> idx;
  for (std::size_t i = 0; i < c.modes.size(); ++i)
    if (c.modes[i].plane == plane) idx.push_back(static_cast<int>(i));
  return idx;
}

}  // namespace

double ModalAssuranceCriterion(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double aa = a.squaredNorm(), bb = b.squaredNorm();
  if (aa == 0 || bb == 0) return 0.0;
  const double ab = a.dot(b);
  return ab * ab / (aa * bb);
}

std::string MacOptions::Validate() const {
  return OptionCheck().AtLeast("slope_length_m", slope_length_m, 0).InClosed("min_mac", min_mac, 0, 1).message();
}

Eigen::VectorXd MacShapeVector(const BendingMode& mode, const MacOptions& options) {
  RequireValid(options, "MacShapeVector");
  Eigen::VectorXd v(mode.displacement.size() + mode.slope.size());
  v << mode.displacement, options.slope_length_m * mode.slope;
  return v;
}

Eigen::MatrixXd MacMatrix(const ModalCondition& a, const ModalCondition& b, BendingPlane plane,
                          const MacOptions& options) {
  RequireValid(options, "MacMatrix");
  const std::vector<int> ia = PlaneModes(a, plane), ib = PlaneModes(b, plane);
  Eigen::MatrixXd mac(static_cast<Eigen::Index>(ia.size()), static_cast<Eigen::Index>(ib.size()));
  for (std::size_t i = 0; i < ia.size(); ++i)
    for (std::size_t j = 0; j < ib.size(); ++j)
      mac(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = ModalAssuranceCriterion(
          MacShapeVector(a.modes[static_cast<std::size_t>(ia[i])], options),
          MacShapeVector(b.modes[static_cast<std::size_t>(ib[j])], options));
  return mac;
}

std::vector<int> MaxSumAssignment(const Eigen::MatrixXd& score) {
  // Kuhn-Munkres with potentials (shortest augmenting paths), minimising the
  // cost -score; rows and columns 1-based inside, index 0 is the virtual start.
  const int n = static_cast<int>(score.rows());
  if (score.cols() != n) throw std::invalid_argument("MaxSumAssignment needs a square matrix");
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(n + 1), 0.0), v(static_cast<std::size_t>(n + 1), 0.0);
  std::vector<int> p(static_cast<std::size_t>(n + 1), 0), way(static_cast<std::size_t>(n + 1), 0);
  auto cost = [&](int i, int j) { return -score(i - 1, j - 1); };
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<std::size_t>(n + 1), inf);
    std::vector<char> used(static_cast<std::size_t>(n + 1), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (used[uj]) continue;
        const double cur = cost(i0, j) - u[static_cast<std::size_t>(i0)] - v[uj];
        if (cur < minv[uj]) {
          minv[uj] = cur;
          way[uj] = j0;
        }
        if (minv[uj] < delta) {
          delta = minv[uj];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (used[uj]) {
          u[static_cast<std::size_t>(p[uj])] += delta;
          v[uj] -= delta;
        } else {
          minv[uj] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> assignment(static_cast<std::size_t>(n), -1);
  for (int j = 1; j <= n; ++j) assignment[static_cast<std::size_t>(p[static_cast<std::size_t>(j)] - 1)] = j - 1;
  return assignment;
}

ModalInterpolator::ModalInterpolator(ModalData data, MacOptions options, const std::string& source)
    : data_(std::move(data)), options_(options) {
  RequireValid(options_, "ModalInterpolator");
  ValidateModalData(data_, source);
  const auto& conds = data_.conditions;
  const std::size_t nk = conds.size();
  for (std::size_t i = 0; i < conds[0].modes.size(); ++i) {
    ModeTrack t;
    t.name = conds[0].modes[i].name;
    t.plane = conds[0].modes[i].plane;
    t.mode_index.assign(nk, -1);
    t.sign.assign(nk, 1.0);
    t.mac.assign(nk, 1.0);
    t.mode_index[0] = static_cast<int>(i);
    tracks_.push_back(std::move(t));
  }
  for (std::size_t k = 0; k + 1 < nk; ++k) {
    const ModalCondition& a = conds[k];
    const ModalCondition& b = conds[k + 1];
    for (BendingPlane plane : {BendingPlane::kPitch, BendingPlane::kYaw}) {
      const std::vector<int> ia = PlaneModes(a, plane), ib = PlaneModes(b, plane);
      if (ia.empty()) continue;
      const Eigen::MatrixXd mac = MacMatrix(a, b, plane, options_);
      const std::vector<int> match = MaxSumAssignment(mac);  // row (rank in a) -> column (rank in b)
      const std::string interval = "t = " + FormatNumber(a.flight_time_s, 6) + " s -> " + FormatNumber(b.flight_time_s, 6) + " s, " +
                                   std::string(BendingPlaneName(plane)) + " plane: ";
      std::string swaps;
      for (ModeTrack& t : tracks_) {
        if (t.plane != plane) continue;
        const int rank_a = static_cast<int>(std::find(ia.begin(), ia.end(), t.mode_index[k]) - ia.begin());
        const int rank_b = match[static_cast<std::size_t>(rank_a)];
        const int ib_idx = ib[static_cast<std::size_t>(rank_b)];
        const BendingMode& ma = a.modes[static_cast<std::size_t>(t.mode_index[k])];
        const BendingMode& mb = b.modes[static_cast<std::size_t>(ib_idx)];
        const double dot = (t.sign[k] * MacShapeVector(ma, options_)).dot(MacShapeVector(mb, options_));
        t.mode_index[k + 1] = ib_idx;
        t.sign[k + 1] = dot < 0 ? -1.0 : 1.0;
        t.mac[k + 1] = mac(rank_a, rank_b);
        if (rank_a != rank_b)
          swaps += std::string(swaps.empty() ? "" : ", ") + "'" + ma.name + "'" + (swaps.empty() ? " continues" : "") +
                   " as '" + mb.name + "' (MAC " + Fixed3(t.mac[k + 1]) + ")";
        if (t.mac[k + 1] < options_.min_mac)
          report_.push_back(interval + "'" + t.name + "' ('" + ma.name + "') matched '" + mb.name + "' with MAC " +
                            Fixed3(t.mac[k + 1]) + " < " + FormatNumber(options_.min_mac, 6) +
                            ": mode identity uncertain (too few stations, or the shape changed)");
      }
      if (!swaps.empty()) report_.push_back(interval + "mode order changed; matched by MAC: " + swaps);
    }
  }
}

ModalCondition ModalInterpolator::At(double t) const {
  ModalCondition out;
  At(t, out);
  return out;
}

void ModalInterpolator::At(double t, ModalCondition& out) const {
  const auto& conds = data_.conditions;
  std::size_t k = 0;
  double w = 0.0;  // weight of condition k + 1
  if (conds.size() == 1 || t <= conds.front().flight_time_s) {
    k = 0;
  } else if (t >= conds.back().flight_time_s) {
    k = conds.size() - 1;
  } else {
    while (conds[k + 1].flight_time_s < t) ++k;
    w = (t - conds[k].flight_time_s) / (conds[k + 1].flight_time_s - conds[k].flight_time_s);
  }
  out.flight_time_s = t;
  if (w == 0.0) {
    out.source = conds[k].source;
  } else {
    out.source.assign(conds[k].source).append(" + ").append(conds[k + 1].source);
  }
  out.modes.resize(tracks_.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const ModeTrack& track = tracks_[i];
    const BendingMode& a = conds[k].modes[static_cast<std::size_t>(track.mode_index[k])];
    BendingMode& m = out.modes[i];
    m.name = track.name;
    m.plane = track.plane;
    m.input_generalized_mass_kg = 1.0;
    const double sa = track.sign[k];
    if (w == 0.0) {
      m.omega_rad_s = a.omega_rad_s;
      m.damping_ratio = a.damping_ratio;
      m.displacement = sa * a.displacement;
      m.slope = sa * a.slope;
      m.bending_moment = sa * a.bending_moment;
    } else {
      const BendingMode& b = conds[k + 1].modes[static_cast<std::size_t>(track.mode_index[k + 1])];
      const double sb = track.sign[k + 1];
      m.omega_rad_s = (1 - w) * a.omega_rad_s + w * b.omega_rad_s;
      m.damping_ratio = (1 - w) * a.damping_ratio + w * b.damping_ratio;
      m.displacement = (1 - w) * sa * a.displacement + w * sb * b.displacement;
      m.slope = (1 - w) * sa * a.slope + w * sb * b.slope;
      m.bending_moment = (1 - w) * sa * a.bending_moment + w * sb * b.bending_moment;
    }
  }
}

}  // namespace lvlin
