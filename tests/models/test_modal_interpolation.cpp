// MAC mode tracking and interpolation in flight time
// (models/modal_interpolation.h).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lib/modal_data.h"
#include "models/modal_interpolation.h"

namespace lvlin {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLength = 30.0;  // m, vehicle length of the constructed beam
constexpr int kStations = 21;

// Shape cos(n pi x / L) along the vehicle, sampled at 21 stations, with its
// slope; `mix` adds a fraction of the next shape (a shape that drifts).
BendingMode CosMode(const std::string& name, BendingPlane plane, int n, double omega, double sign = 1.0,
                    double mix = 0.0) {
  BendingMode m;
  m.name = name;
  m.plane = plane;
  m.omega_rad_s = omega;
  m.damping_ratio = 0.005;
  m.displacement.resize(kStations);
  m.slope.resize(kStations);
  for (int s = 0; s < kStations; ++s) {
    const double x = kLength * s / (kStations - 1);
    const double k1 = n * kPi / kLength, k2 = (n + 1) * kPi / kLength;
    m.displacement(s) = sign * (std::cos(k1 * x) + mix * std::cos(k2 * x));
    m.slope(s) = sign * (-k1 * std::sin(k1 * x) - mix * k2 * std::sin(k2 * x));
  }
  m.bending_moment = Eigen::VectorXd::Constant(1, sign * 1000.0 * n);
  return m;
}

ModalData SwapData() {
  ModalData d;
  for (int s = 0; s < kStations; ++s) d.stations.push_back("sta" + std::to_string(s));
  d.load_stations = {"sta10"};
  // Physical modes A (shape n = 1) and B (n = 2). Their frequencies cross
  // between 50 s and 100 s, so the structural solver lists them in the other
  // order at 100 s, and it also flipped the sign of A's eigenvector there.
  ModalCondition c0{0.0, {CosMode("pitch1", BendingPlane::kPitch, 1, 10.0),
                          CosMode("pitch2", BendingPlane::kPitch, 2, 20.0),
                          CosMode("yaw1", BendingPlane::kYaw, 1, 11.0)}, "t000.csv"};
  ModalCondition c1{50.0, {CosMode("pitch1", BendingPlane::kPitch, 1, 16.0),
                           CosMode("pitch2", BendingPlane::kPitch, 2, 22.0),
                           CosMode("yaw1", BendingPlane::kYaw, 1, 12.0)}, "t050.csv"};
  ModalCondition c2{100.0, {CosMode("pitch1", BendingPlane::kPitch, 2, 24.0, 1.0, 0.05),
                            CosMode("pitch2", BendingPlane::kPitch, 1, 28.0, -1.0, 0.05),
                            CosMode("yaw1", BendingPlane::kYaw, 1, 13.0)}, "t100.csv"};
  d.conditions = {c0, c1, c2};
  return d;
}

TEST(Mac, ClosedFormValues) {
  Eigen::VectorXd a(3), b(3), c(3);
  a << 1, 2, 3;
  b << -2, -4, -6;
  c << 1, 1, -1;
  EXPECT_DOUBLE_EQ(ModalAssuranceCriterion(a, b), 1.0);  // scale and sign do not matter
  EXPECT_DOUBLE_EQ(ModalAssuranceCriterion(a, c), 0.0);  // orthogonal
  c << 1, 0, 0;
  EXPECT_DOUBLE_EQ(ModalAssuranceCriterion(a, c), 1.0 / 14.0);
  EXPECT_EQ(ModalAssuranceCriterion(a, Eigen::VectorXd::Zero(3)), 0.0);
}

TEST(Mac, HungarianBeatsGreedy) {
  // Greedy takes 0.9 first and ends with 0.9 + 0.1; the best sum is 0.8 + 0.85.
  Eigen::MatrixXd s(2, 2);
  s << 0.9, 0.8, 0.85, 0.1;
  EXPECT_EQ(MaxSumAssignment(s), (std::vector<int>{1, 0}));
  Eigen::MatrixXd s3(3, 3);
  s3 << 0.2, 0.9, 0.1,  //
      0.1, 0.3, 0.95,   //
      0.97, 0.2, 0.1;
  EXPECT_EQ(MaxSumAssignment(s3), (std::vector<int>{1, 2, 0}));
}

TEST(ModalInterpolation, ModeOrderSwapIsTrackedByShapeAndReported) {
  const ModalInterpolator interp(SwapData());
  ASSERT_EQ(interp.tracks().size(), 3u);
  const ModeTrack& a = interp.tracks()[0];
  EXPECT_EQ(a.name, "pitch1");
  EXPECT_EQ(a.mode_index, (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(a.sign, (std::vector<double>{1, 1, -1}));
  EXPECT_GT(a.mac[2], 0.99);
  EXPECT_EQ(interp.tracks()[1].mode_index, (std::vector<int>{1, 1, 0}));
  EXPECT_EQ(interp.tracks()[2].mode_index, (std::vector<int>{2, 2, 2}));

  ASSERT_EQ(interp.report().size(), 1u);
  EXPECT_EQ(interp.report()[0],
            "t = 50 s -> 100 s, pitch plane: mode order changed; matched by MAC: 'pitch1' continues as 'pitch2' "
            "(MAC 0.997), 'pitch2' as 'pitch1' (MAC 0.997)");

  // Frequency of each physical mode is piecewise linear through its own
  // data: A 10 -> 16 -> 28 rad/s, B 20 -> 22 -> 24 rad/s. Index-based
  // interpolation would give A 20 rad/s at 75 s, not 22.
  for (double t = 0; t <= 100.0; t += 5.0) {
    const ModalCondition c = interp.At(t);
    const double wa = t <= 50 ? 10 + 6 * t / 50 : 16 + 12 * (t - 50) / 50;
    const double wb = t <= 50 ? 20 + 2 * t / 50 : 22 + 2 * (t - 50) / 50;
    EXPECT_NEAR(c.modes[0].omega_rad_s, wa, 1e-12) << t;
    EXPECT_NEAR(c.modes[1].omega_rad_s, wb, 1e-12) << t;
    EXPECT_NEAR(c.modes[2].omega_rad_s, 11 + 2 * t / 100, 1e-12) << t;
    EXPECT_EQ(c.modes[0].name, "pitch1");
  }
  // The shape of A at 75 s is the mean of its sign-aligned shapes: still A.
  const ModalCondition mid = interp.At(75.0);
  const BendingMode pure_a = CosMode("a", BendingPlane::kPitch, 1, 1.0);
  EXPECT_GT(ModalAssuranceCriterion(MacShapeVector(mid.modes[0]), MacShapeVector(pure_a)), 0.998);
  EXPECT_GT(mid.modes[0].displacement(0), 0.95);   // not cancelled by the flipped eigenvector
  EXPECT_NEAR(mid.modes[0].bending_moment(0), 1000.0, 1e-9);
  EXPECT_NEAR(mid.modes[1].bending_moment(0), 2000.0, 1e-9);
  // Held outside the data.
  EXPECT_EQ(interp.At(-5.0).modes[0].omega_rad_s, 10.0);
  EXPECT_EQ(interp.At(150.0).modes[0].omega_rad_s, 28.0);
  EXPECT_EQ(interp.At(150.0).modes[0].displacement(0), -SwapData().conditions[2].modes[1].displacement(0));
}

// G7 Appendix A bending data (docs/references.md section 2): three
// pitch modes at t = 0.5, 72 and 152 s, slopes sigma at SN400, SN966 and the
// swivel, displacement 1 at the swivel (G7 gives none at SN400 and SN966:
// 0 here). With four numbers per mode the MAC cannot separate the shapes
// well: tracking keeps G7's order (as G7 intends) but flags the weak matches.
ModalData G7() {
  const double omega[3][3] = {{16.5, 41.6, 67.4}, {18.9, 60.7, 87.1}, {41.1, 72.9, 238.0}};
  const double mass[3][3] = {{37069, 36047, 64213}, {23204, 139372, 26853}, {17513, 32982, 20723}};
  const double sigma[3][3][3] = {
      {{0.12598, 0.0063, -0.25262}, {-0.23031, 0.34022, -1.07644}, {-0.18045, -0.39961, -0.89239}},
      {{0.01444, -0.09055, -0.26673}, {-0.17815, 1.86089, -0.31201}, {-0.2126, -0.56102, 1.85367}},
      {{0.2044, 0.10138, -0.9521}, {-0.48392, 0.71588, -0.09514}, {-0.45112, -1.20735, 1.11549}}};
  const double time[3] = {0.5, 72.0, 152.0};
  ModalData d;
  d.stations = {"sn400", "sn966", "pivot"};
  for (int k = 0; k < 3; ++k) {
    ModalCondition c;
    c.flight_time_s = time[k];
    for (int i = 0; i < 3; ++i) {
      BendingMode m;
      m.name = "pitch" + std::to_string(i + 1);
      m.omega_rad_s = omega[k][i];
      m.damping_ratio = 0.005;
      m.input_generalized_mass_kg = mass[k][i];
      m.displacement = Eigen::Vector3d(0, 0, 1);
      m.slope = Eigen::Vector3d(sigma[k][0][i], sigma[k][1][i], sigma[k][2][i]);
      NormalizeToUnitModalMass(m);
      c.modes.push_back(m);
    }
    d.conditions.push_back(c);
  }
  return d;
}

TEST(ModalInterpolation, G7AppendixAKeepsOrderAndFlagsWeakMatches) {
  const ModalInterpolator interp(G7());
  for (int i = 0; i < 3; ++i) EXPECT_EQ(interp.tracks()[static_cast<std::size_t>(i)].mode_index, (std::vector<int>{i, i, i}));
  EXPECT_NEAR(interp.tracks()[0].mac[1], 0.9853, 1e-4);
  EXPECT_NEAR(interp.tracks()[2].mac[1], 0.0045, 1e-4);
  EXPECT_NEAR(interp.tracks()[1].mac[2], 0.6311, 1e-4);
  ASSERT_EQ(interp.report().size(), 2u);
  EXPECT_EQ(interp.report()[0],
            "t = 0.5 s -> 72 s, pitch plane: 'pitch2' ('pitch2') matched 'pitch2' with MAC 0.565 < 0.6: mode "
            "identity uncertain (too few stations, or the shape changed)");
  EXPECT_EQ(interp.report()[1].substr(0, 54), "t = 0.5 s -> 72 s, pitch plane: 'pitch3' ('pitch3') ma");
  // Mode 1 at 36.25 s: halfway between 16.5 and 18.9 rad/s.
  EXPECT_NEAR(interp.At(36.25).modes[0].omega_rad_s, 17.7, 1e-12);
}

}  // namespace
}  // namespace lvlin
