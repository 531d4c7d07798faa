#include "models/atmosphere.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "lib/format_number.h"

namespace lvlin {
namespace {

struct Layer {
  double base_H_m;    // geopotential base altitude
  double gradient;    // dT_M/dH, K/m'
  double base_T_K;    // molecular-scale temperature at the base
  double base_p_Pa;   // pressure at the base
};

// g0 M0 / R*, K per geopotential metre.
constexpr double kHydrostatic = us1976::kG0_m_s2 * us1976::kMolarMass_kg_kmol /
                                us1976::kGasConstant_J_kmolK;

double LayerPressure(const Layer& l, double H) {
  const double T = l.base_T_K + l.gradient * (H - l.base_H_m);
  if (l.gradient == 0.0) return l.base_p_Pa * std::exp(-kHydrostatic * (H - l.base_H_m) / l.base_T_K);
  return l.base_p_Pa * std::pow(l.base_T_K / T, kHydrostatic / l.gradient);
}

// The seven layers of US 1976 below 84.852 km', base pressures chained from
// p0 by the hydrostatic equation (so they agree with the standard's printed
// base pressures to its printed digits).
const std::array<Layer, 7>& Layers() {
  static const std::array<Layer, 7> layers = [] {
    constexpr std::array<double, 7> base_H = {0, 11000, 20000, 32000, 47000, 51000, 71000};
    constexpr std::array<double, 7> grad = {-6.5e-3, 0, 1.0e-3, 2.8e-3, 0, -2.8e-3, -2.0e-3};
    std::array<Layer, 7> l{};
    l[0] = {0.0, grad[0], 288.15, 101325.0};
    for (size_t i = 1; i < l.size(); ++i) {
      const Layer& prev = l[i - 1];
      l[i].base_H_m = base_H[i];
      l[i].gradient = grad[i];
      l[i].base_T_K = prev.base_T_K + prev.gradient * (base_H[i] - prev.base_H_m);
      l[i].base_p_Pa = LayerPressure(prev, base_H[i]);
    }
    return l;
  }();
  return layers;
}

AtmosphereSample Standard(double H) {
  const auto& layers = Layers();
  size_t i = layers.size() - 1;
  while (i > 0 && H < layers[i].base_H_m) --i;
  const Layer& l = layers[i];
  AtmosphereSample s;
  s.temperature_K = l.base_T_K + l.gradient * (H - l.base_H_m);
  s.pressure_Pa = LayerPressure(l, H);
  s.density_kg_m3 = s.pressure_Pa * us1976::kMolarMass_kg_kmol /
                    (us1976::kGasConstant_J_kmolK * s.temperature_K);
  s.speed_of_sound_m_s = std::sqrt(us1976::kGamma * us1976::kAirGasConstant_J_kgK * s.temperature_K);
  return s;
}

std::vector<double> Logs(const std::vector<double>& v, const InputLocation& where,
                         const std::vector<int>& point_lines, const char* what) {
  std::vector<double> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] > 0.0) || !std::isfinite(v[i])) {
      InputLocation at = where;
      if (i < point_lines.size()) at.line = point_lines[i];
      throw InputError(at, std::string(what) + " must be positive, got " + FormatNumber(v[i]));
    }
    out[i] = std::log(v[i]);
  }
  return out;
}

}  // namespace

double us1976::GeopotentialAltitude(double z) { return kEarthRadius_m * z / (kEarthRadius_m + z); }

AtmosphereSample Atmosphere::UsStandard1976AtGeopotential(double H) { return Standard(H); }

Atmosphere Atmosphere::FromTable(std::vector<double> z, std::vector<double> T,
                                 std::vector<double> p, std::vector<double> rho,
                                 const InputLocation& where, const std::vector<int>& point_lines) {
  if (T.size() != z.size() || p.size() != z.size() || rho.size() != z.size())
    throw InputError(where, "atmosphere table columns differ in length");
  CheckStrictlyIncreasing(z, where, point_lines);
  Logs(T, where, point_lines, "temperature");
  Atmosphere a;
  a.temperature_K_ = Table1D(z, T, where, point_lines);
  a.log_pressure_ = Table1D(z, Logs(p, where, point_lines, "pressure"), where, point_lines);
  a.log_density_ = Table1D(z, Logs(rho, where, point_lines, "density"), where, point_lines);
  a.altitude_m_ = std::move(z);
  return a;
}

AtmosphereSample Atmosphere::At(double z) const {
  if (is_standard()) return Standard(us1976::GeopotentialAltitude(z));
  const double z_end = std::clamp(z, altitude_m_.front(), altitude_m_.back());
  AtmosphereSample s;
  s.temperature_K = temperature_K_(z_end);
  s.pressure_Pa = std::exp(log_pressure_(z_end));
  s.density_kg_m3 = std::exp(log_density_(z_end));
  if (z != z_end) {  // beyond the table: continue with the standard's ratios
    const AtmosphereSample at = Standard(us1976::GeopotentialAltitude(z));
    const AtmosphereSample end = Standard(us1976::GeopotentialAltitude(z_end));
    s.temperature_K *= at.temperature_K / end.temperature_K;
    s.pressure_Pa *= at.pressure_Pa / end.pressure_Pa;
    s.density_kg_m3 *= at.density_kg_m3 / end.density_kg_m3;
  }
  s.speed_of_sound_m_s = std::sqrt(us1976::kGamma * us1976::kAirGasConstant_J_kgK * s.temperature_K);
  return s;
}

}  // namespace lvlin
