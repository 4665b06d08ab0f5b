// The moment-jump check on its own (estimator/moment_jump.hpp, docs/method.md 6 "A surface step"):
// its threshold is sigmas * moment_std * sqrt(1 + 1/5) about the mean of the last five moments.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tyrefric/estimator/moment_jump.hpp"

using tyrefric::estimator::MomentJumpDetector;

namespace {
// sqrt(1 + 1/5) * 3 * 4 N m: the sigma of one sample less the mean of five others, times 3.
const double kThreshold = 3.0 * 4.0 * std::sqrt(1.2);

MomentJumpDetector primed(double level) {
  MomentJumpDetector d(3.0, 4.0);
  for (int i = 0; i < MomentJumpDetector::kWindow; ++i) EXPECT_FALSE(d.update(level));
  return d;
}
}  // namespace

TEST(MomentJump, FiresJustBeyondItsClosedFormThresholdEitherWay) {
  EXPECT_TRUE(primed(20.0).update(20.0 + kThreshold + 0.01));
  EXPECT_FALSE(primed(20.0).update(20.0 + kThreshold - 0.01));
  EXPECT_TRUE(primed(-30.0).update(-30.0 - kThreshold - 0.01));  // a moment falling as much: the same
  EXPECT_FALSE(primed(-30.0).update(-30.0 - kThreshold + 0.01));
}

TEST(MomentJump, TheReferenceIsTheMeanOfTheLastFive) {
  // After six moments the window holds the last five, 10 ... 18 (mean 14): the 200 has left it.
  MomentJumpDetector d(3.0, 4.0);
  d.update(200.0);
  for (double m : {10.0, 12.0, 14.0, 16.0}) d.update(m);
  EXPECT_TRUE(d.update(18.0));  // 18 against the mean of 200, 10, 12, 14, 16 (50.4): a jump
  EXPECT_FALSE(d.update(14.0 + kThreshold - 0.01));  // against 10 ... 18 (mean 14): none
  MomentJumpDetector e(3.0, 4.0);
  for (double m : {10.0, 12.0, 14.0, 16.0, 18.0}) e.update(m);
  EXPECT_TRUE(e.update(14.0 + kThreshold + 0.01));
}

TEST(MomentJump, NeverBeforeTheWindowIsFullNorWhenOffAndANonFiniteMomentRestartsIt) {
  MomentJumpDetector d(3.0, 4.0);
  for (int i = 0; i < MomentJumpDetector::kWindow; ++i) EXPECT_FALSE(d.update(i % 2 == 0 ? 0.0 : 1000.0));
  MomentJumpDetector off(0.0, 4.0);
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(off.update(i % 2 == 0 ? 0.0 : 1000.0));
  MomentJumpDetector r = primed(20.0);
  EXPECT_FALSE(r.update(std::numeric_limits<double>::quiet_NaN()));
  for (int i = 0; i < MomentJumpDetector::kWindow - 1; ++i) EXPECT_FALSE(r.update(100.0 * i));  // refilling
  r.reset();
  EXPECT_FALSE(r.update(1000.0));  // after reset the window is empty again
}
