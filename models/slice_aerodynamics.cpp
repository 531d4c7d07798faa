#include "models/slice_aerodynamics.h"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "lib/errors.h"
#include "lib/format_number.h"

namespace lvlin {
namespace {

// Below this sin(alpha_total) the coefficient over sin is replaced by its
// limit (derivative over cos).
constexpr double kSinFloor = 1e-6;

// C(M, alpha_t) / sin(alpha_t) at the table's cell for (M, alpha_t),
// smooth through alpha_t = 0 when C(M, 0) = 0.
double OverSin(const Table2D& table, const Table2D::Cell& cell, double sin_a, double cos_a) {
  if (sin_a > kSinFloor) return table.At(cell) / sin_a;
  return table.DerivativeYAt(cell) / cos_a;
}

// q += Phi_u^T F + Phi_theta^T M (BendingModes::GeneralizedForce of one
// slice) one mode at a time: the sums in the order of the matrix-vector
// products, without their calls and temporaries per slice.
void AddGeneralizedForce(const StationModalShape& shape, const Eigen::Vector3d& F, const Eigen::Vector3d& M,
                         Eigen::VectorXd& q) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const auto u = shape.displacement.col(j);
    const auto r = shape.rotation.col(j);
    q(j) += (u(0) * F(0) + u(1) * F(1) + u(2) * F(2)) + (r(0) * M(0) + r(1) * M(1) + r(2) * M(2));
  }
}

Eigen::Matrix3d SmallRotation(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, theta / angle).toRotationMatrix();
}

}  // namespace

std::string SliceName(int i, int n) {
  const int width = n > 99 ? 3 : 2;
  std::string digits = std::to_string(i + 1);
  if (static_cast<int>(digits.size()) < width) digits.insert(0, width - digits.size(), '0');
  return "slice" + digits;
}

SliceAerodynamics::SliceAerodynamics(std::vector<AeroSliceParams> slices, const std::string& source)
    : slices_(std::move(slices)) {
  const int n = size();
  for (int i = 0; i < n; ++i) {
    AeroSliceParams& s = slices_[i];
    if (s.name.empty()) s.name = SliceName(i, n);
    const std::string key = "aero.slice[" + std::to_string(i) + "].";
    auto fail = [&](const std::string& k, const std::string& msg) {
      throw InputError({source, std::nullopt, key + k}, msg);
    };
    if (!std::isfinite(s.station)) fail("station_m", "must be finite, got " + FormatNumber(s.station));
    if (i > 0 && !(s.station > slices_[i - 1].station))
      fail("station_m", "must exceed the previous slice's station (" +
                            FormatNumber(slices_[i - 1].station) + " m), got " + FormatNumber(s.station));
    if (!(s.length > 0)) fail("length_m", "must be positive, got " + FormatNumber(s.length));
    if (!(s.reference_area > 0))
      fail("reference_area_m2", "must be positive, got " + FormatNumber(s.reference_area));
    const std::array<std::pair<const Table2D*, const char*>, 3> tables = {
        {{&s.cn, "cn"}, {&s.ca, "ca"}, {&s.cm, "cm"}}};
    for (const auto& [t, name] : tables) {
      if (t->empty()) fail(name, "missing table");
      if (t->y().front() != 0.0)
        fail(name, "the angle-of-attack grid must start at 0 deg (total angle of attack), got " +
                       FormatNumber(t->y().front() * 180.0 / std::numbers::pi) + " deg");
      if (t->y().back() > std::numbers::pi + 1e-12)
        fail(name, "the angle-of-attack grid must end at or below 180 deg, got " +
                       FormatNumber(t->y().back() * 180.0 / std::numbers::pi) + " deg");
    }
    for (const auto& [t, name] : {tables[0], tables[2]})
      for (int m = 0; m < static_cast<int>(t->x().size()); ++m)
        if (t->z()(m, 0) != 0.0)
          fail(name, "must be 0 at 0 deg angle of attack (axisymmetric slice), got " +
                         FormatNumber(t->z()(m, 0)) + " at Mach " + FormatNumber(t->x()[m]));
    one_grid_.push_back(s.cn.SameGrid(s.ca) && s.cn.SameGrid(s.cm));
  }
}

SliceAeroLoads SliceAerodynamics::Evaluate(const SliceFlowInput& flow, const Eigen::Vector3d& reference_point_B,
                                           const std::vector<SliceElasticState>& elastic) const {
  SliceAeroLoads out;
  Evaluate(flow, reference_point_B, elastic, &out);
  return out;
}

void SliceAerodynamics::Evaluate(const SliceFlowInput& flow, const Eigen::Vector3d& reference_point_B,
                                 const std::vector<SliceElasticState>& elastic, SliceAeroLoads* out) const {
  const int n = size();
  if (!elastic.empty() && static_cast<int>(elastic.size()) != n)
    throw std::invalid_argument("SliceAerodynamics::Evaluate: " + std::to_string(elastic.size()) +
                                " elastic states for " + std::to_string(n) + " slices");
  out->reference_point_B = reference_point_B;
  out->force_B.setZero();
  out->moment_B.setZero();
  out->slices.resize(n);
  const Eigen::Matrix3d R_BI = flow.R_IB.transpose();
  const double rho = flow.density_kg_m3;
  for (int i = 0; i < n; ++i) {
    const AeroSliceParams& s = slices_[i];
    SliceLoad& L = out->slices[i];
    Eigen::Vector3d p(s.station, 0, 0);
    Eigen::Vector3d v_el = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R_BS = Eigen::Matrix3d::Identity();
    if (!elastic.empty()) {
      p += elastic[i].displacement;
      v_el = elastic[i].velocity;
      R_BS = SmallRotation(elastic[i].rotation);
    }
    L.point_B = p;
    L.altitude = (flow.origin_from_earth_centre_I + flow.R_IB * p).norm() - flow.earth_radius;
    Eigen::Vector3d v_rel_I = flow.velocity_I;
    if (flow.wind_I) v_rel_I -= flow.wind_I(L.altitude);
    const Eigen::Vector3d v_B = R_BI * v_rel_I + flow.omega_B.cross(p) + v_el;
    const Eigen::Vector3d v_S = R_BS.transpose() * v_B;
    L.air_velocity_S = v_S;
    const double u = v_S.x(), v = v_S.y(), w = v_S.z();
    const double speed = v_S.norm();
    const double perp = std::hypot(v, w);
    if (flow.local_angles) {
      const double u_reg = std::hypot(u, kAirspeedFloor);
      L.alpha_local = std::atan2(w, u_reg);
      L.beta_local = std::atan2(v, u_reg);
    } else {
      L.alpha_local = L.beta_local = 0.0;
    }
    L.alpha_total = std::atan2(perp, u);
    L.mach = speed / flow.speed_of_sound_m_s;
    L.dynamic_pressure = 0.5 * rho * speed * speed;

    const double sin_a = speed > 0 ? perp / speed : 0.0;
    const double cos_a = speed > 0 ? u / speed : 1.0;
    const Table2D::Cell cn_cell = s.cn.Locate(L.mach, L.alpha_total);
    const bool one_grid = one_grid_[static_cast<std::size_t>(i)] != 0;
    const Table2D::Cell ca_cell = one_grid ? cn_cell : s.ca.Locate(L.mach, L.alpha_total);
    const Table2D::Cell cm_cell = one_grid ? cn_cell : s.cm.Locate(L.mach, L.alpha_total);
    const double g_n = OverSin(s.cn, cn_cell, sin_a, cos_a);
    const double g_m = OverSin(s.cm, cm_cell, sin_a, cos_a);
    const double k = 0.5 * rho * s.reference_area * speed;
    const Eigen::Vector3d force_S(-L.dynamic_pressure * s.reference_area * s.ca.At(ca_cell), -k * g_n * v,
                                  -k * g_n * w);
    const Eigen::Vector3d moment_S = k * s.length * g_m * Eigen::Vector3d(0, w, -v);
    L.force_B = R_BS * force_S;
    L.moment_B = R_BS * moment_S;
    out->force_B += L.force_B;
    out->moment_B += (p - reference_point_B).cross(L.force_B) + L.moment_B;
  }
}

std::vector<SliceElasticState> SliceAerodynamics::ElasticStates(const BendingModes& modes,
                                                                const Eigen::VectorXd& eta,
                                                                const Eigen::VectorXd& eta_dot) const {
  std::vector<SliceElasticState> out;
  ElasticStates(modes, eta, eta_dot, &out);
  return out;
}

void SliceAerodynamics::ElasticStates(const BendingModes& modes, const Eigen::VectorXd& eta,
                                      const Eigen::VectorXd& eta_dot, std::vector<SliceElasticState>* out) const {
  if (modes.num_modes() == 0) {
    out->assign(slices_.size(), SliceElasticState{});
    return;
  }
  out->resize(slices_.size());
  for (size_t i = 0; i < slices_.size(); ++i) {
    SliceElasticState& e = (*out)[i];
    // Phi_u eta, Phi_theta eta, Phi_u eta_dot column by column: the sums in
    // the order of a matrix-vector product, without its call per slice.
    const StationModalShape& shape = ShapeOf(modes, i);
    e.displacement.setZero();
    e.rotation.setZero();
    e.velocity.setZero();
    for (Eigen::Index j = 0; j < shape.displacement.cols(); ++j) {
      e.displacement += shape.displacement.col(j) * eta(j);
      e.rotation += shape.rotation.col(j) * eta(j);
      e.velocity += shape.displacement.col(j) * eta_dot(j);
    }
  }
}

Eigen::VectorXd SliceAerodynamics::GeneralizedForce(const BendingModes& modes,
                                                    const SliceAeroLoads& loads) const {
  if (modes.num_modes() == 0) return Eigen::VectorXd::Zero(0);
  if (loads.slices.size() != slices_.size())
    throw std::invalid_argument("SliceAerodynamics::GeneralizedForce: " + std::to_string(loads.slices.size()) +
                                " slice loads for " + std::to_string(slices_.size()) + " slices");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(modes.num_modes());
  for (std::size_t i = 0; i < slices_.size(); ++i)
    AddGeneralizedForce(ShapeOf(modes, i), loads.slices[i].force_B, loads.slices[i].moment_B, q);
  return q;
}

void SliceAerodynamics::BindStations(const std::vector<std::string>& modal_stations) {
  station_of_slice_.assign(slices_.size(), -1);
  for (std::size_t i = 0; i < slices_.size(); ++i)
    for (std::size_t s = 0; s < modal_stations.size(); ++s)
      if (modal_stations[s] == slices_[i].name) station_of_slice_[i] = static_cast<int>(s);
  bound_stations_ = modal_stations.size();
}

const StationModalShape& SliceAerodynamics::ShapeOf(const BendingModes& modes, std::size_t slice) const {
  if (slice < station_of_slice_.size() && station_of_slice_[slice] >= 0 && modes.stations().size() == bound_stations_)
    return modes.AtIndex(static_cast<std::size_t>(station_of_slice_[slice]));
  return modes.At(slices_[slice].name);
}

Eigen::VectorXd SliceGeneralizedForce(const SliceAeroLoads& loads,
                                      const std::vector<const StationModalShape*>& shapes) {
  if (shapes.size() != loads.slices.size())
    throw std::invalid_argument("SliceGeneralizedForce: " + std::to_string(shapes.size()) +
                                " shapes for " + std::to_string(loads.slices.size()) + " slices");
  if (shapes.empty()) return Eigen::VectorXd::Zero(0);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(shapes.front()->displacement.cols());
  for (size_t i = 0; i < shapes.size(); ++i)
    AddGeneralizedForce(*shapes[i], loads.slices[i].force_B, loads.slices[i].moment_B, q);
  return q;
}

}  // namespace lvlin
