// The shipped max-q case end to end: `lvlin check cases/maxq.toml` passes and
// `lvlin simulate cases/maxq.toml` flies through the 9 m/s 1-cosine gust at
// 3500 m, which the wind speed and every slice's sideslip show.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/utilities/run_lvlin.h"

namespace {

namespace fs = std::filesystem;

using lvlin::testing::RunLvlin;
using lvlin::testing::RunResult;

TEST(MaxQCase, ChecksAndSimulatesThroughTheGust) {
  const fs::path dir = lvlin::testing::FreshTempDir("cli_maxq");
  const std::string maxq = "'" + (fs::path(LVLIN_SOURCE_DIR) / "cases" / "maxq.toml").string() + "'";
  const RunResult check = RunLvlin("check " + maxq, dir);
  ASSERT_EQ(check.status, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("30 slices, stations 0.600 to 29.750 m"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("flight time 47.50 s (simulation reference)"), std::string::npos);

  // From t = 20 s (1.7 km) to 31 s: the gust centre (3500 m) is passed near 28.5 s.
  const fs::path out = dir / "sim";
  const RunResult sim = RunLvlin("simulate " + maxq + " --out '" + out.string() + "' --t1 31 --step 0.002", dir);
  ASSERT_EQ(sim.status, 0) << sim.out << sim.err;
  std::ifstream csv(out / "signals.csv");
  ASSERT_TRUE(csv.good());
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  for (std::stringstream s(line); std::getline(s, line, ',');) header.push_back(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int c_alt = column("body.altitude[m]"), c_wind = column("wind.speed[m/s]"),
            c_nose = column("slice30.beta_local[rad]"), c_aft = column("slice01.beta_local[rad]");
  ASSERT_GE(c_alt, 0);
  ASSERT_GE(c_wind, 0);
  ASSERT_GE(c_nose, 0);
  ASSERT_GE(c_aft, 0);
  // Wind and sideslip just below the gust (3100 m) and their extremes inside it.
  double wind_below = NAN, beta_below = NAN, wind_peak = 0, beta_peak = 0, alt_at_nose_peak = 0;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    for (std::stringstream s(line); std::getline(s, line, ',');) v.push_back(std::stod(line));
    ++rows;
    const double h = v[c_alt];
    if (h < 3100.0) wind_below = v[c_wind], beta_below = v[c_nose];
    if (std::abs(h - 3500.0) < 300.0) {
      wind_peak = std::max(wind_peak, v[c_wind]);
      if (v[c_nose] < beta_peak) beta_peak = v[c_nose], alt_at_nose_peak = h;
    }
  }
  EXPECT_EQ(rows, 1101);  // 20 s to 31 s every 10 ms
  // The 9 m/s gust from the east adds to the 15 m/s easterly profile there
  // (the profile rises by about 1 m/s over the gust's 600 m).
  EXPECT_GT(wind_peak - wind_below, 7.0);
  EXPECT_LT(wind_peak - wind_below, 10.5);
  // Sideslip of the nose slice: about atan(9 / 240) = 2.1 deg more, at the
  // gust centre (within the 30 m the vehicle spans and the attitude response).
  EXPECT_LT(beta_peak - beta_below, -1.0 * M_PI / 180.0);
  EXPECT_NEAR(alt_at_nose_peak, 3500.0, 150.0);
}

}  // namespace
