// US Standard Atmosphere 1976 against its printed table
// (docs/references.md §4), to the printed digits: each check
// allows half a unit of the last printed digit.
#include <gtest/gtest.h>

#include <cmath>

#include "lib/errors.h"
#include "models/atmosphere.h"

namespace lvlin {
namespace {

struct Printed {
  double T_K, p_Pa, rho, a_m_s;
  double dT, dp, drho, da;  // half a unit of the last printed digit
};

void ExpectPrinted(const AtmosphereSample& s, const Printed& ref) {
  EXPECT_NEAR(s.temperature_K, ref.T_K, ref.dT);
  EXPECT_NEAR(s.pressure_Pa, ref.p_Pa, ref.dp);
  EXPECT_NEAR(s.density_kg_m3, ref.rho, ref.drho);
  EXPECT_NEAR(s.speed_of_sound_m_s, ref.a_m_s, ref.da);
}

TEST(Atmosphere, SeaLevel) {
  ExpectPrinted(Atmosphere::UsStandard1976().At(0.0),
                {288.150, 101325.0, 1.22500, 340.294, 5e-4, 0.05, 5e-6, 5e-4});
}

TEST(Atmosphere, Geometric3500m) {
  ExpectPrinted(Atmosphere::UsStandard1976().At(3500.0),
                {265.413, 65780.4, 0.863402, 326.592, 5e-4, 0.05, 5e-7, 5e-4});
}

TEST(Atmosphere, Geometric11000m) {
  ExpectPrinted(Atmosphere::UsStandard1976().At(11000.0),
                {216.774, 22700.0, 0.364802, 295.154, 5e-4, 0.05, 5e-7, 5e-4});
}

TEST(Atmosphere, Geopotential11000m) {
  ExpectPrinted(Atmosphere::UsStandard1976AtGeopotential(11000.0),
                {216.650, 22632.06, 0.363918, 295.070, 5e-4, 0.005, 5e-7, 5e-4});
  // The same point reached through its geometric altitude z = r0 H / (r0 - H).
  const double z = us1976::kEarthRadius_m * 11000.0 / (us1976::kEarthRadius_m - 11000.0);
  EXPECT_NEAR(us1976::GeopotentialAltitude(z), 11000.0, 1e-9);
  EXPECT_NEAR(Atmosphere().At(z).pressure_Pa, 22632.06, 0.005);
}

TEST(Atmosphere, ContinuousAcrossLayerBases) {
  const Atmosphere atm;
  for (double H : {11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0}) {
    const auto below = Atmosphere::UsStandard1976AtGeopotential(H - 1e-6);
    const auto above = Atmosphere::UsStandard1976AtGeopotential(H + 1e-6);
    EXPECT_NEAR(below.pressure_Pa / above.pressure_Pa, 1.0, 1e-9) << H;
    EXPECT_NEAR(below.temperature_K, above.temperature_K, 1e-8) << H;
  }
  // Printed top of the standard: 86 km geometric, p = 0.37338 Pa, T_M = 186.946 K.
  const auto top = atm.At(86000.0);
  EXPECT_NEAR(top.pressure_Pa, 0.37338, 5e-5);
  EXPECT_NEAR(top.temperature_K, 186.946, 5e-3);
}

TEST(Atmosphere, SiteTableInterpolatesLogPressureAndContinuesWithStandard) {
  const Atmosphere site = Atmosphere::FromTable({0.0, 1000.0}, {300.0, 293.5},
                                                {100000.0, 88000.0}, {1.16, 1.04});
  const auto mid = site.At(500.0);
  EXPECT_NEAR(mid.temperature_K, 296.75, 1e-12);
  EXPECT_NEAR(mid.pressure_Pa, std::sqrt(100000.0 * 88000.0), 1e-6);
  EXPECT_NEAR(mid.density_kg_m3, std::sqrt(1.16 * 1.04), 1e-12);
  EXPECT_NEAR(mid.speed_of_sound_m_s, std::sqrt(1.4 * us1976::kAirGasConstant_J_kgK * 296.75),
              1e-12);
  // Above the table: the standard's ratio from the table's top.
  const Atmosphere std76;
  const auto up = site.At(3000.0);
  EXPECT_NEAR(up.pressure_Pa, 88000.0 * std76.At(3000.0).pressure_Pa / std76.At(1000.0).pressure_Pa,
              1e-6);
  EXPECT_FALSE(site.is_standard());
}

TEST(Atmosphere, SiteTableRejectsNonPositivePressure) {
  try {
    Atmosphere::FromTable({0.0, 1000.0}, {300.0, 290.0}, {1e5, -1.0}, {1.2, 1.1},
                          {"site.toml", std::nullopt, "environment.atmosphere.pressure_Pa"},
                          {12, 13});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "site.toml:13: environment.atmosphere.pressure_Pa: pressure must be "
                           "positive, got -1");
  }
}

}  // namespace
}  // namespace lvlin
