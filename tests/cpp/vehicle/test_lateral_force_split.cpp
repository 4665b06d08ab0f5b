// Per-wheel slip angles and the slip-angle split of the axle force (vehicle/lateral_force_split.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "tyrefric/tyre/brush.hpp"
#include "tyrefric/vehicle/lateral_force_split.hpp"

using namespace tyrefric::vehicle;

namespace {
VehicleParameters golf() {
  VehicleParameters p;
  p.mass = 1500.0;
  p.yaw_inertia = 2500.0;
  p.cg_to_front_axle = 1.09;
  p.cg_to_rear_axle = 1.49;
  p.track_width = 1.54;
  return p;
}
}  // namespace

TEST(FrontWheelSlipAngles, EachWheelFromItsOwnContactPointVelocity) {
  // Hand calculation: vx 15, vy -0.3, r 0.375 (R 40 m), delta 0.05. Front axle lateral velocity
  // -0.3 + 1.09*0.375 = 0.10875; left wheel moves forward at 15 - 0.375*0.77, right at 15 + 0.375*0.77.
  const FrontWheelSlipAngles a = front_wheel_slip_angles(golf(), 15.0, -0.3, 0.375, 0.05, 0.05);
  ASSERT_TRUE(a.valid);
  EXPECT_NEAR(a.left, 0.05 - std::atan2(0.10875, 15.0 - 0.28875), 1e-15);
  EXPECT_NEAR(a.right, 0.05 - std::atan2(0.10875, 15.0 + 0.28875), 1e-15);
  EXPECT_GT(a.right, a.left);  // the outer (right) wheel in a left turn moves faster: smaller kinematic angle
  EXPECT_FALSE(front_wheel_slip_angles(golf(), 0.0, 0.0, 0.0, 0.0, 0.0).valid);
  EXPECT_FALSE(front_wheel_slip_angles(golf(), 15.0, NAN, 0.0, 0.0, 0.0).valid);
}

TEST(SaturatingLateralForce, IsTheBrushForceCurve) {
  // The brush with C = 2 c_p a^2 gives the same Fy for the same (C, mu, Fz, alpha), whatever a is.
  for (double alpha : {-0.2, -0.05, -0.01, 0.0, 0.003, 0.02, 0.08, 0.3}) {
    for (double mu : {0.3, 1.0}) {
      const double fz = 4000.0, c = 60000.0;
      const auto brush = tyrefric::tyre::brush_forward(mu, fz, 0.06, alpha, c);
      EXPECT_NEAR(saturating_lateral_force(alpha, fz, mu, c), brush.fy, 1e-9 * fz) << alpha << " " << mu;
    }
  }
  EXPECT_EQ(saturating_lateral_force(0.05, 4000.0, 0.0, 60000.0), 0.0);
}

TEST(SplitBySlipAngle, LinearRangeSharesByCorneringStiffnessNotByLoad) {
  // Small, equal slip angles: F_i = C_i alpha, so the share is C_l/(C_l + C_r), not Fz_l/(Fz_l + Fz_r).
  const WheelForceModelInput l{0.002, 2000.0, 1.0, 26500.0}, r{0.002, 6000.0, 1.0, 56300.0};
  const LateralForceSplit s = split_by_slip_angle(1000.0, l, r);
  ASSERT_TRUE(s.by_slip_angle);
  const double fl = saturating_lateral_force(0.002, 2000.0, 1.0, 26500.0);
  const double fr = saturating_lateral_force(0.002, 6000.0, 1.0, 56300.0);
  EXPECT_NEAR(s.left_share, fl / (fl + fr), 1e-15);
  EXPECT_NEAR(s.left_share, 26500.0 / (26500.0 + 56300.0), 2e-3);  // the linear limit
  EXPECT_NEAR(s.forces.left + s.forces.right, 1000.0, 1e-9);
  EXPECT_GT(s.left_share, 0.25 + 0.05);  // a load split would give 0.25
}

TEST(SplitBySlipAngle, SaturatedLowMuWheelGetsItsLimit) {
  // mu-split: the left wheel on mu 0.3 is saturated, the right on mu 1.0 is not.
  const WheelForceModelInput l{0.10, 3000.0, 0.3, 40000.0}, r{0.10, 5000.0, 1.0, 52000.0};
  const double fl = saturating_lateral_force(0.10, 3000.0, 0.3, 40000.0);
  EXPECT_NEAR(fl, 0.3 * 3000.0, 1e-9);  // full sliding: mu Fz
  const LateralForceSplit s = split_by_slip_angle(fl + saturating_lateral_force(0.10, 5000.0, 1.0, 52000.0), l, r);
  ASSERT_TRUE(s.by_slip_angle);
  EXPECT_NEAR(s.forces.left, 900.0, 1e-6);
}

TEST(SplitBySlipAngle, FallsBackToTheLoadSplitWithoutARatio) {
  const WheelForceModelInput l{0.01, 3000.0, 1.0, 40000.0}, r{-0.01, 5000.0, 1.0, 52000.0};  // opposite signs
  LateralForceSplit s = split_by_slip_angle(800.0, l, r);
  EXPECT_FALSE(s.by_slip_angle);
  EXPECT_NEAR(s.forces.left, 300.0, 1e-12);
  EXPECT_NEAR(s.left_share, 3000.0 / 8000.0, 1e-15);
  const WheelForceModelInput z{0.0, 3000.0, 1.0, 40000.0};
  s = split_by_slip_angle(800.0, z, z);  // straight ahead: no ratio
  EXPECT_FALSE(s.by_slip_angle);
  EXPECT_NEAR(s.forces.left, 400.0, 1e-12);
}

TEST(SplitByPredictedForces, SharesInTheRatioOfAnyLawsPredictions) {
  // Predictions from another force law (a table's force curve): the axle force in their ratio,
  // the sum kept; a ratio of opposite signs or under 2 % of the wheels' capacity falls back to load.
  LateralForceSplit s = split_by_predicted_forces(1500.0, 600.0, 1400.0, 2400.0, 4000.0, 3000.0, 5000.0);
  ASSERT_TRUE(s.by_slip_angle);
  EXPECT_NEAR(s.left_share, 0.3, 1e-15);
  EXPECT_NEAR(s.forces.left + s.forces.right, 1500.0, 1e-9);
  EXPECT_NEAR(s.forces.left, 450.0, 1e-9);
  s = split_by_predicted_forces(1500.0, -600.0, 1400.0, 2400.0, 4000.0, 3000.0, 5000.0);
  EXPECT_FALSE(s.by_slip_angle);
  EXPECT_NEAR(s.forces.left, 1500.0 * 3000.0 / 8000.0, 1e-9);
  s = split_by_predicted_forces(100.0, 50.0, 70.0, 2400.0, 4000.0, 3000.0, 5000.0);  // 120 N < 2 % of 6400 N
  EXPECT_FALSE(s.by_slip_angle);
}
