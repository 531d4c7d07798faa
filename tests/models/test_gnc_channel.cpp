// A GNC channel with its numbers scheduled in flight time
// (models/gnc_channel.h): the channel at t is the stages' product built from
// the numbers at t; the order may not change.

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>
#include <vector>

#include "lib/errors.h"
#include "models/gnc_channel.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

GncStage Stage(GncStage::Kind kind, std::vector<Table1D> numbers) {
  GncStage s;
  s.kind = kind;
  s.numbers = std::move(numbers);
  return s;
}

void ExpectSameCoefficients(const TransferFunction& a, const TransferFunction& b, double tol) {
  ASSERT_EQ(a.num.size(), b.num.size());
  ASSERT_EQ(a.den.size(), b.den.size());
  for (std::size_t i = 0; i < a.num.size(); ++i) EXPECT_NEAR(a.num[i], b.num[i], tol * std::abs(b.num[i])) << i;
  for (std::size_t i = 0; i < a.den.size(); ++i) EXPECT_NEAR(a.den[i], b.den[i], tol * std::abs(b.den[i])) << i;
}

TEST(GncChannel, AnUnscheduledChannelIsItsTransferFunctionAtEveryTime) {
  const TransferFunction pd = Pd(2.0, 0.8, 0.02);
  const GncChannel ch = pd;
  EXPECT_FALSE(ch.scheduled());
  EXPECT_TRUE(ch.knots().empty());
  for (double t : {0.0, 50.0, 1e4}) ExpectSameCoefficients(ch.At(t), pd, 0.0);
  EXPECT_EQ(ch.CheckedOrder({}), 1);
}

TEST(GncChannel, NumbersAreInterpolatedThenTheStagesBuilt) {
  // kp 2 -> 0.5 over [10, 20] s; the low-pass 8 -> 4 Hz over [15, 25] s.
  const double w = 2 * std::numbers::pi;
  const GncChannel ch({Stage(GncStage::Kind::kPd, {Table1D({10.0, 20.0}, {2.0, 0.5}), Table1D::Constant(0.8),
                                                   Table1D::Constant(0.02)}),
                       Stage(GncStage::Kind::kLowPass2, {Table1D({15.0, 25.0}, {w * 8.0, w * 4.0}),
                                                         Table1D::Constant(0.7)})});
  EXPECT_TRUE(ch.scheduled());
  EXPECT_EQ(ch.knots(), (std::vector<double>{10.0, 15.0, 20.0, 25.0}));
  EXPECT_EQ(ch.CheckedOrder({}), 3);
  // Held before the first knot and after the last; linear in each number
  // between (a product of interpolated numbers, not interpolated products).
  ExpectSameCoefficients(ch.At(0.0), Cascade(Pd(2.0, 0.8, 0.02), LowPass2(w * 8.0, 0.7)), 1e-15);
  ExpectSameCoefficients(ch.At(17.5), Cascade(Pd(0.875, 0.8, 0.02), LowPass2(w * 7.0, 0.7)), 1e-14);
  ExpectSameCoefficients(ch.At(99.0), Cascade(Pd(0.5, 0.8, 0.02), LowPass2(w * 4.0, 0.7)), 1e-15);
}

TEST(GncChannel, AScheduleThatChangesTheOrderIsRefused) {
  // A lag's time constant cannot reach 0 (a positive rule), but a PD's
  // derivative filter can when there is no derivative: order 1 -> 0.
  const GncChannel ch({Stage(GncStage::Kind::kPd, {Table1D::Constant(2.0), Table1D::Constant(0.0),
                                                   Table1D({0.0, 5.0}, {0.02, 0.0})})});
  EXPECT_EQ(testing::InputErrorOf([&] { ch.CheckedOrder({"case.toml", 12, "gnc.roll"}); }),
            "case.toml:12: gnc.roll: the schedule changes the controller's order from 1 at t = 0 s to 0 "
            "at t = 5 s; a schedule may change the numbers of a channel, not its structure");
  // With a derivative, the same zero makes one knot improper.
  const GncChannel improper({Stage(GncStage::Kind::kPd, {Table1D::Constant(2.0), Table1D::Constant(0.8),
                                                         Table1D({0.0, 5.0}, {0.02, 0.0})})});
  EXPECT_EQ(testing::InputErrorOf([&] { improper.CheckedOrder({"case.toml", 12, "gnc.roll"}); }),
            "case.toml:12: gnc.roll: at the scheduled knot t = 5 s: an unfiltered derivative (tau = 0) "
            "is improper; give a filter time constant");
  // A stage with the wrong number of tables is a programming error.
  EXPECT_THROW(GncChannel({Stage(GncStage::Kind::kLag, {})}), std::invalid_argument);
  EXPECT_THROW(GncChannel(std::vector<GncStage>{}), std::invalid_argument);
}

}  // namespace
}  // namespace lvlin
