// Vehicle quantities of docs/method.md 2 against hand calculations written here.
#include <gtest/gtest.h>

#include <cmath>

#include "tyrefric/tyre/contact_length.hpp"
#include "tyrefric/vehicle/bicycle_model.hpp"
#include "tyrefric/vehicle/steering.hpp"
#include "tyrefric/vehicle/velocity.hpp"
#include "tyrefric/vehicle/wheel_load.hpp"
#include "tyrefric/vehicle/yaw_acceleration.hpp"

using namespace tyrefric::vehicle;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kPi = 3.14159265358979323846;
VehicleParameters golf() {  // thesis appendix A1
  VehicleParameters p;
  p.mass = 1590.0, p.yaw_inertia = 3156.6, p.cg_to_front_axle = 1.09, p.cg_to_rear_axle = 1.48;
  p.cg_height = 0.58, p.track_width = 1.60, p.front_roll_stiffness_share = 0.6;
  return p;
}
}  // namespace

TEST(Steering, RatioAndTable) {
  const SteeringModel ratio(14.96);
  EXPECT_NEAR(ratio.wheel_angle(90 * kDeg).wheel_angle, 90 * kDeg / 14.96, 1e-15);
  EXPECT_NEAR(ratio.steering_wheel_angle(0.1).wheel_angle, 1.496, 1e-12);
  EXPECT_TRUE(ratio.wheel_angle(NAN).out_of_range);
  const SteeringModel table({-0.5, 0.0, 1.0}, {-0.04, 0.0, 0.06});
  EXPECT_NEAR(table.wheel_angle(0.5).wheel_angle, 0.03, 1e-15);
  EXPECT_NEAR(table.wheel_angle(-0.25).wheel_angle, -0.02, 1e-15);
  EXPECT_TRUE(table.wheel_angle(2.0).out_of_range);
  EXPECT_NEAR(table.wheel_angle(2.0).wheel_angle, 0.06, 0);
  EXPECT_THROW(SteeringModel(0.0), std::invalid_argument);
}

TEST(Steering, ToeAndComplianceSteerEachWheel) {
  // Left turn, delta 3 deg, 5' toe-in per wheel, 0.15 deg/kN: left (inner) 1200 N, right 1800 N.
  const WheelAlignment alignment{0.00145, 0.15 * kDeg / 1000.0};
  const WheelSteerAngles w = wheel_steer_angles(3 * kDeg, alignment, 1200.0, 1800.0);
  EXPECT_NEAR(w.left, 3 * kDeg - 0.00145 - 0.18 * kDeg, 1e-15);   // toe-in steers the left wheel right
  EXPECT_NEAR(w.right, 3 * kDeg + 0.00145 - 0.27 * kDeg, 1e-15);  // ... the right one left
  // Straight ahead without force only the toe remains; an unknown force steers nothing.
  const WheelSteerAngles straight = wheel_steer_angles(0.0, alignment, NAN, 0.0);
  EXPECT_DOUBLE_EQ(straight.left, -0.00145);
  EXPECT_DOUBLE_EQ(straight.right, 0.00145);
  const WheelSteerAngles none = wheel_steer_angles(0.05, WheelAlignment{}, 1200.0, 1800.0);
  EXPECT_EQ(none.left, 0.05);
  EXPECT_EQ(none.right, 0.05);
}

TEST(Velocity, TransferFromTheSensorToTheCg) {
  // vx = vx_s + r y_s = 20 + 0.5*(-0.85) = 19.575; vy = vy_s - r x_s = 0.1 - 0.5*0.3 = -0.05.
  const auto v = cg_velocity(20.0, 0.1, 0.5, Eigen::Vector2d(0.3, -0.85));
  EXPECT_NEAR(v.vx, 19.575, 1e-12);
  EXPECT_NEAR(v.vy, -0.05, 1e-12);
  const auto s = sensor_velocity(v.vx, v.vy, 0.5, Eigen::Vector2d(0.3, -0.85));
  EXPECT_NEAR(s.vx, 20.0, 1e-12);
  EXPECT_NEAR(s.vy, 0.1, 1e-12);
}

TEST(BicycleModel, AxleForcesSatisfyBothEquilibria) {
  const VehicleParameters p = golf();
  for (double delta : {0.0, 0.05, -0.2}) {
    const double ay = 5.0, rdot = 0.2;
    const auto f = axle_lateral_forces(p, ay, rdot, delta);
    EXPECT_NEAR(f.front * std::cos(delta) + f.rear, p.mass * ay, 1e-9);
    EXPECT_NEAR(p.cg_to_front_axle * f.front * std::cos(delta) - p.cg_to_rear_axle * f.rear, p.yaw_inertia * rdot, 1e-9);
  }
  // Steady state, straight wheels: Fy_F = m ay l_R / L = 1590*5*1.48/2.57 = 4578.21 N.
  EXPECT_NEAR(axle_lateral_forces(p, 5.0, 0.0, 0.0).front, 4578.21, 0.01);
}

TEST(BicycleModel, SlipAnglesByHand) {
  // beta = 0.2/20 = 0.01; alpha_F = 0.04 - (0.2 + 1.09*0.3)/20 = 0.01365; alpha_R = -(0.2 - 1.48*0.3)/20 = 0.0122.
  const auto s = slip_angles(golf(), 20.0, 0.2, 0.3, 0.04);
  EXPECT_NEAR(s.sideslip, 0.01, 1e-15);
  EXPECT_NEAR(s.front, 0.01365, 1e-15);
  EXPECT_NEAR(s.rear, 0.0122, 1e-15);
  const auto zero = slip_angles(golf(), 0.0, 0.2, 0.3, 0.04);
  EXPECT_EQ(zero.front, 0.0);
}

TEST(BicycleModel, SplitByLoad) {
  const auto s = split_by_load(3000.0, 2000.0, 4000.0);
  EXPECT_NEAR(s.left, 1000.0, 1e-12);
  EXPECT_NEAR(s.right, 2000.0, 1e-12);
  const auto even = split_by_load(3000.0, 0.0, 4000.0);
  EXPECT_NEAR(even.left, 1500.0, 0);
}

TEST(WheelLoad, TableFromArmAngle) {
  const double g = kStandardGravity;
  const WheelLoadTable t({-16 * kDeg, 0.0, 16 * kDeg}, {194 * g, 450 * g, 706 * g}, 200 * g, 700 * g);
  EXPECT_NEAR(t.load(0.0).fz, 450 * g, 1e-9);
  EXPECT_NEAR(t.load(4 * kDeg).fz, 514 * g, 1e-9);  // 16 kg per degree
  EXPECT_FALSE(t.load(4 * kDeg).out_of_range);
  EXPECT_TRUE(t.load(-16 * kDeg).out_of_range);  // 194 kg < 200 kg
  EXPECT_TRUE(t.load(NAN).out_of_range);
  EXPECT_NEAR(t.arm_angle(514 * g), 4 * kDeg, 1e-12);
  // Beyond the table: the edge segment extended, not clamped.
  const auto& a = t.arm_angles();
  const auto& l = t.loads();
  const double slope = (a.back() - a[a.size() - 2]) / (l.back() - l[l.size() - 2]);
  EXPECT_NEAR(t.arm_angle(l.back() + 1000.0), a.back() + 1000.0 * slope, 1e-12);
  EXPECT_GT(t.arm_angle(l.back() + 1000.0), a.back());
}

TEST(WheelLoad, LoadTransferModelByHand) {
  // static: 0.5*1590*9.80665*1.48/2.57 = 4489.690 N; transfer: 1590*5*0.58/1.6*0.6 = 1729.125 N.
  const auto f = load_transfer_wheel_loads(golf(), 5.0);
  EXPECT_NEAR(f.left, 4489.690 - 1729.125, 0.01);
  EXPECT_NEAR(f.right, 4489.690 + 1729.125, 0.01);
}

TEST(YawAcceleration, RampGivesItsSlopeAndAConstantGivesZero) {
  YawAccelerationFilter f(5.0, 0.1);
  double rdot = 0;
  for (int i = 0; i <= 2000; ++i) rdot = f.update(i * 1e-3, 0.3 + 0.4 * i * 1e-3);
  EXPECT_NEAR(rdot, 0.4, 1e-9);
  YawAccelerationFilter c(5.0, 0.1);
  for (int i = 0; i <= 100; ++i) rdot = c.update(i * 0.01, 0.2);
  EXPECT_NEAR(rdot, 0.0, 1e-15);
}

TEST(YawAcceleration, MinusThreeDecibelsAtTheCutOff) {
  // r = A sin(w t): r_dot amplitude A w |H(w)| with |H| = 1/sqrt(2) at the cut-off.
  const double fc = 5.0, w = 2 * kPi * fc, amplitude = 0.1, dt = 1e-4;
  YawAccelerationFilter f(fc, 0.1);
  double peak = 0.0;
  for (int i = 0; i <= 40000; ++i) {
    const double r = f.update(i * dt, amplitude * std::sin(w * i * dt));
    if (i * dt > 2.0) peak = std::max(peak, std::fabs(r));
  }
  EXPECT_NEAR(peak, amplitude * w / std::sqrt(2.0), 0.002 * amplitude * w);
}

TEST(YawAcceleration, GapsAndBadSamplesRestartOrHold) {
  YawAccelerationFilter f(5.0, 0.1);
  for (int i = 0; i < 100; ++i) f.update(i * 0.01, 0.1 * i * 0.01);
  const double before = f.value();
  EXPECT_EQ(f.update(NAN, 1.0), before);
  EXPECT_EQ(f.update(5.0, 1.0), 0.0);  // 4 s gap: restart
  EXPECT_TRUE(f.warming_up());
  EXPECT_EQ(f.update(4.0, 1.0), 0.0);  // time going backwards: restart
}

TEST(ContactLength, FootprintTableAndEffectiveTrail) {
  using namespace tyrefric::tyre;
  LoadCurve table;
  table.fz = {1608.0, 2413.0, 3217.0};
  table.values = {0.03772, 0.04798, 0.05662};
  const ContactLength footprint(HalfLengthSource::footprint, table);
  EXPECT_NEAR(footprint.half_length(2413.0).value, 0.04798, 1e-15);
  // Halfway between 2413 and 3217 N: (0.04798 + 0.05662)/2 = 0.0523.
  EXPECT_NEAR(footprint.half_length(2815.0).value, 0.0523, 1e-12);
  EXPECT_TRUE(footprint.half_length(5000.0).extrapolated);
  LoadCurve trail = table;
  trail.values = {0.02, 0.025, 0.03};
  const ContactLength effective(HalfLengthSource::effective_trail, trail);
  EXPECT_NEAR(effective.half_length(1608.0).value, 0.06, 1e-15);  // a_eff = 3 t0
}
