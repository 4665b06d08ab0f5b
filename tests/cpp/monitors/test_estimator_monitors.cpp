// The monitors inside FrictionEstimator::step: a flagged sample does not update the fused mu,
// faults make the estimate "unknown" (estimate_invalid), and it recovers when the fault clears.
// Samples: the estimator's closed-loop steady-cornering helper (brush forward model through the
// same corner geometry), with a tiny deterministic dither so that live signals change on every
// sample as real ones do.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <string>

#include "../estimator/closed_loop.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

using namespace tyrefric::estimator;

namespace {

constexpr double kDt = 0.01;
const std::string kDefault = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml";

// The thesis' route: axle force split by load (thesis 6.6), sigma from the sensor noise alone.
// These closed loops build each wheel's Fy with that split, so this is the estimator that must
// reproduce them exactly; the slip-angle split is tested against an independent truth elsewhere.
EstimatorConfig thesis_route(EstimatorConfig c) {
  c.estimator.lateral_force_split = LateralForceSplitMode::load;
  c.estimator.model_error = ModelErrorConfig{};
  // A clean chain's sigma_Mz (these drives carry no noise): with the bundled 4 N m a sample at
  // u ~ 0.37 bounds mu only from below (docs/method.md 6, "upper end").
  c.estimator.input_std.aligning_moment = 0.5;
  // These tests are about the monitors' fault flags on a brush-consistent drive at u ~ 0.37, where
  // the brush route knows mu only to sigma ~ 0.1: judge validity by faults with a wider sigma limit.
  c.estimator.monitors.max_valid_std = 0.3;
  return c;
}

const EstimatorConfig& config() {
  static const EstimatorConfig c = thesis_route(load_config(kDefault));
  return c;
}

// Steady left-hand circle, R = 40 m at 12 m/s, the same mu on both wheels, dithered.
SensorSample cornering(int k, double mu = 1.0, double mu_fr = -1.0) {
  SensorSample s =
      tyrefric::testing::steady_cornering(config(), k * kDt, 12.0, 40.0, mu, mu_fr > 0 ? mu_fr : mu, nullptr);
  const double d = std::sin(1.7 * k) * 1e-4;
  s.steering_wheel_angle += d;
  s.ay += d;
  s.yaw_rate += 1e-2 * d;
  s.vx_sensor += d;
  s.vy_sensor += d;
  s.tie_rod_force_fl += 100 * d;
  s.tie_rod_force_fr -= 100 * d;
  s.arm_angle_fl += 1e-2 * d;
  s.arm_angle_fr -= 1e-2 * d;
  return s;
}

// Straight at 20 m/s, every signal near zero but alive.
SensorSample straight(int k) {
  SensorSample s;
  s.t = k * kDt;
  const double d = std::sin(1.3 * k) * 1e-4;
  s.steering_wheel_angle = d;
  s.ay = 10 * d;
  s.yaw_rate = 0.1 * d;
  s.vx_sensor = 20.0 + d;
  s.vy_sensor = d;
  s.tie_rod_force_fl = 100 * d;
  s.tie_rod_force_fr = -100 * d;
  s.arm_angle_fl = 1e-2 * d;
  s.arm_angle_fr = -1e-2 * d;
  return s;
}

bool valid(const WheelState& w) { return !has(w.flags, Flag::estimate_invalid); }

}  // namespace

TEST(EstimatorMonitors, HealthyCorneringIsValidWithoutFaultFlags) {
  FrictionEstimator est(config());
  FrictionState st;
  for (int k = 0; k < 300; ++k) st = est.step(cornering(k));
  for (const WheelState* w : {&st.fl, &st.fr}) {
    EXPECT_EQ(w->flags & kFaultFlags, 0u) << flag_names(w->flags).size();
    EXPECT_TRUE(valid(*w));
    EXPECT_NEAR(w->mu_potential, 1.0, 0.01);
  }
}

TEST(EstimatorMonitors, FrozenTieRodChannelIsFlaggedOnItsWheelAndHoldsItsEstimate) {
  const auto& mc = config().estimator.monitors.input_health;
  FrictionEstimator est(config());
  FrictionState st;
  const int k_freeze = 300;
  double frozen = 0.0, mu_at_freeze = 0.0;
  int flagged = -1;
  for (int k = 0; k < 500; ++k) {
    SensorSample s = cornering(k);
    if (k == k_freeze) frozen = s.tie_rod_force_fl;
    if (k >= k_freeze) s.tie_rod_force_fl = frozen;
    st = est.step(s);
    if (k == k_freeze) mu_at_freeze = st.fl.mu_potential;
    if (flagged < 0 && has(st.fl.flags, Flag::signal_stuck)) flagged = k;
    EXPECT_FALSE(has(st.fr.flags, Flag::signal_stuck)) << k;
  }
  // The value last changed at k_freeze; stuck after stuck_time_s more.
  EXPECT_EQ(flagged, k_freeze + static_cast<int>(std::lround(mc.stuck_time_s / kDt)));
  EXPECT_FALSE(valid(st.fl));
  EXPECT_TRUE(valid(st.fr));
  EXPECT_FALSE(has(st.fl.flags, Flag::measurement_accepted));
  EXPECT_NEAR(st.fl.mu_potential, mu_at_freeze, 1e-3);  // held (a frozen value of a steady corner is still right)
}

TEST(EstimatorMonitors, ClippedSampleDoesNotUpdateTheFusion) {
  FrictionEstimator est(config());
  FrictionState st;
  for (int k = 0; k < 300; ++k) st = est.step(cornering(k));
  const double before = st.fl.mu_potential;
  SensorSample s = cornering(300);
  s.tie_rod_force_fl = 9900.0;  // 9.9 V at 1000 N/V: within 0.2 V of the 10 V range
  st = est.step(s);
  EXPECT_TRUE(has(st.fl.flags, Flag::tie_rod_clipping));
  EXPECT_FALSE(has(st.fl.flags, Flag::measurement_accepted));
  EXPECT_FALSE(valid(st.fl));
  EXPECT_DOUBLE_EQ(st.fl.mu_potential, before);
  EXPECT_TRUE(valid(st.fr));
}

TEST(EstimatorMonitors, TimeGoingBackwardsFlagsBothWheelsThenRecovers) {
  const auto& mc = config().estimator.monitors.input_health;
  FrictionEstimator est(config());
  FrictionState st;
  for (int k = 0; k < 300; ++k) st = est.step(cornering(k));
  SensorSample s = cornering(299);
  s.t = 2.5;  // back in time
  st = est.step(s);
  EXPECT_TRUE(has(st.fl.flags, Flag::time_base_fault));
  EXPECT_TRUE(has(st.fr.flags, Flag::time_base_fault));
  EXPECT_TRUE(has(st.vehicle.flags, Flag::time_base_fault));
  EXPECT_FALSE(valid(st.fl));
  // Held time_fault_hold_s of forward time after the last backwards stamp, then valid again.
  const int hold = static_cast<int>(std::lround(mc.time_fault_hold_s / kDt));
  for (int k = 300; k < 300 + hold; ++k) st = est.step(cornering(k));
  EXPECT_TRUE(has(st.fl.flags, Flag::time_base_fault));
  for (int k = 300 + hold; k < 310 + hold; ++k) st = est.step(cornering(k));
  EXPECT_FALSE(has(st.fl.flags, Flag::time_base_fault));
  EXPECT_TRUE(valid(st.fl));
}

TEST(EstimatorMonitors, DriveTorqueInvalidatesThePureLateralModel) {
  const auto& mc = config().estimator.monitors.longitudinal_slip;
  FrictionEstimator est(config());
  FrictionState st;
  for (int k = 0; k < 300; ++k) st = est.step(cornering(k));
  for (int k = 300; k < 350; ++k) {
    SensorSample s = cornering(k);
    s.drive_torque = 2.0 * mc.max_drive_torque;
    st = est.step(s);
    EXPECT_TRUE(has(st.fl.flags, Flag::longitudinal_slip));
    EXPECT_FALSE(has(st.fl.flags, Flag::measurement_accepted));
  }
  const int hold = static_cast<int>(std::lround(mc.hold_s / kDt));
  for (int k = 350; k < 350 + hold + 1; ++k) st = est.step(cornering(k));
  EXPECT_FALSE(has(st.fr.flags, Flag::longitudinal_slip));
  EXPECT_TRUE(valid(st.fr));
}

TEST(EstimatorMonitors, StraightLineTieRodOffsetIsCompensatedInTheNextCorner) {
  // 2 s straight at 20 m/s with a 150 N offset on the left tie rod, then the corner with the same
  // offset. With the monitor the corner's estimate is unbiased; without it, it is not.
  auto run = [](bool monitor) {
    EstimatorConfig c = config();
    c.estimator.monitors.tie_rod_offset.enabled = monitor;
    c.estimator.monitors.left_right.enabled = false;  // isolate the offset path
    FrictionEstimator est(c);
    FrictionState st;
    int k = 0;
    for (; k < 200; ++k) {
      SensorSample s = straight(k);
      s.tie_rod_force_fl += 150.0;
      st = est.step(s);
    }
    EXPECT_EQ(has(st.fl.flags, Flag::tie_rod_offset_compensated), monitor);
    for (; k < 600; ++k) {
      SensorSample s = cornering(k, 0.8);
      s.tie_rod_force_fl += 150.0;
      st = est.step(s);
    }
    return st.fl.mu_potential;
  };
  // mu = 0.8 in the corner (the fusion starts at initial_mu = 1.0, so "never updated" also fails).
  EXPECT_NEAR(run(true), 0.8, 0.01);
  EXPECT_GT(std::fabs(run(false) - 0.8), 0.05);
}

TEST(EstimatorMonitors, LongHoldWithoutExcitationBecomesUnknown) {
  const EstimatorConfig& c = config();
  FrictionEstimator est(c);
  FrictionState st;
  for (int k = 0; k < 300; ++k) st = est.step(cornering(k));
  ASSERT_TRUE(valid(st.fl));
  // Straight driving: not observable, the fused estimate holds and its sigma grows with the
  // random walk, sigma^2 = sigma0^2 + q^2 t, past max_valid_std after at most max_valid_std^2/q^2.
  const double q = c.estimator.fusion.process_noise_per_sqrt_s, limit = c.estimator.monitors.max_valid_std;
  const int steps = static_cast<int>(std::ceil(limit * limit / (q * q) / kDt)) + 2;
  for (int k = 300; k < 300 + steps; ++k) st = est.step(straight(k));
  EXPECT_GT(st.fl.mu_potential_std, limit);
  EXPECT_TRUE(has(st.fl.flags, Flag::estimate_invalid));
  EXPECT_EQ(st.fl.flags & kFaultFlags, 0u);  // not a fault: just unknown
}

TEST(EstimatorMonitors, LeftRightInconsistencyBlocksOnlyWhereConfigured) {
  // The closed-loop helper with mu 1.0 left and 0.6 right gives each wheel its own slip angle:
  // a disagreement no rigid axle can produce, so the verdict is "inconsistent" (alpha_F from the
  // kinematics is far from what the re-split needs). By default it is reported, not acted upon.
  auto run = [](bool blocks) {
    EstimatorConfig c = config();
    c.estimator.monitors.left_right.inconsistent_blocks = blocks;
    c.estimator.monitors.left_right.max_sample_std = 10.0;  // every sample is evidence: the mechanism alone
    FrictionEstimator est(c);
    FrictionState st;
    for (int k = 0; k < 300; ++k) st = est.step(cornering(k, 1.0, 0.6));
    return st;
  };
  const FrictionState reported = run(false);
  EXPECT_TRUE(has(reported.fl.flags, Flag::left_right_inconsistent));
  EXPECT_FALSE(has(reported.fl.flags, Flag::mu_split));
  EXPECT_TRUE(has(reported.fr.flags, Flag::measurement_accepted));
  EXPECT_TRUE(valid(reported.fr));
  const FrictionState blocked = run(true);
  EXPECT_TRUE(has(blocked.fl.flags, Flag::left_right_inconsistent));
  EXPECT_FALSE(has(blocked.fr.flags, Flag::measurement_accepted));
  EXPECT_FALSE(valid(blocked.fl));
  EXPECT_FALSE(valid(blocked.fr));
}

TEST(EstimatorMonitors, LeftRightIgnoresSamplesWhoseOwnSigmaIsLarge) {
  // The same disagreement, but the mu 1.0 wheel's per-sample sigma is above max_sample_std: an
  // ill-conditioned sample is no left/right evidence, so nothing is flagged (with every sample as
  // evidence, the test above flags it).
  EstimatorConfig c = config();
  FrictionEstimator est(c);
  FrictionState st;
  double largest_std = 0.0;
  for (int k = 0; k < 300; ++k) {
    st = est.step(cornering(k, 1.0, 0.6));
    if (k > 100) largest_std = std::max(largest_std, st.fl.mu_potential_sample_std);
  }
  ASSERT_GT(largest_std, c.estimator.monitors.left_right.max_sample_std);
  EXPECT_FALSE(has(st.fl.flags, Flag::left_right_inconsistent));
  EXPECT_FALSE(has(st.fl.flags, Flag::mu_split));
}
