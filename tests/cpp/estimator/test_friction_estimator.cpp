// The estimator end to end: closed loop against the brush forward model, surface step, mirror
// symmetry, hostile inputs, and the fusion on its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "closed_loop.hpp"
#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"
#include "tyrefric/estimator/fusion.hpp"

using namespace tyrefric;
using namespace tyrefric::estimator;

namespace {
const std::string kDefault = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml";
// The thesis' route: axle force split by load (thesis 6.6), sigma from the sensor noise alone.
// These closed loops build each wheel's Fy with that split, so this is the estimator that must
// reproduce them exactly; the slip-angle split is tested against an independent truth elsewhere.
EstimatorConfig thesis_route(EstimatorConfig c) {
  c.estimator.lateral_force_split = LateralForceSplitMode::load;
  c.estimator.model_error = ModelErrorConfig{};
  // The synthetic drives carry no noise: a clean chain's sigma_Mz, so that a sample's upper end
  // (a trail upper_bound_sigmas sigma longer, docs/method.md 6) stays bounded up to lambda 0.9 as with a
  // good sensor; the bundled 4 N m leaves only a lower bound there.
  c.estimator.input_std.aligning_moment = 0.5;
  return c;
}

const EstimatorConfig& default_config() {
  static const EstimatorConfig c = thesis_route(load_config(kDefault));
  return c;
}
constexpr double kDt = 0.01;  // 100 Hz

bool all_finite(const WheelState& w) {
  for (double v : {w.fz, w.fy, w.mz_total, w.mz_caster, w.mz_vertical, w.mz_pneumatic, w.mz_tyre, w.half_contact_length,
                   w.trail, w.adhesion_fraction, w.transition_point, w.mu_used, w.mu_potential_mz, w.mu_potential_fy,
                   w.mu_potential_sample_std, w.mu_potential, w.mu_potential_std, w.time_since_update, w.mu_available,
                   w.caster, w.kingpin, w.tie_rod_lever_arm, w.zero_slip_trail_learned}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}
bool all_finite(const FrictionState& s) {
  const VehicleState& v = s.vehicle;
  for (double x : {s.t, v.steering_angle, v.vx, v.vy, v.sideslip_angle, v.slip_angle_front, v.slip_angle_rear,
                   v.fy_front, v.fy_rear, v.yaw_acceleration}) {
    if (!std::isfinite(x)) return false;
  }
  return all_finite(s.fl) && all_finite(s.fr);
}
}  // namespace

TEST(ClosedLoop, RecoversMuPerWheelWithinOnePercentForAdhesionInTheObservableRange) {
  const EstimatorConfig& c = default_config();
  int checked = 0;
  for (double vx : {9.0, 12.0, 15.0}) {
    for (double radius : {40.0, -40.0}) {
      for (double lambda = 0.1; lambda <= 0.9 + 1e-9; lambda += 0.1) {
        // The other wheel sweeps the other way; mu follows from the wanted lambda.
        const auto [mu_fl, mu_fr] = tyrefric::testing::mu_for_adhesion(c, vx, radius, lambda, 1.0 - lambda);
        tyrefric::testing::CorneringTruth truth;
        SensorSample s = tyrefric::testing::steady_cornering(c, 0.0, vx, radius, mu_fl, mu_fr, &truth);
        ASSERT_TRUE(truth.feasible);
        ASSERT_NEAR(truth.adhesion_fl, lambda, 1e-6);
        ASSERT_NEAR(truth.adhesion_fr, 1.0 - lambda, 1e-6);
        FrictionEstimator est(c);
        FrictionState st;
        for (int k = 0; k < 200; ++k) {  // steady state: the same sample, advancing time
          s.t = k * kDt;
          st = est.step(s);
        }
        const std::pair<const WheelState*, double> wheels[2] = {{&st.fl, mu_fl}, {&st.fr, mu_fr}};
        const double lambdas[2] = {truth.adhesion_fl, truth.adhesion_fr};
        for (int i = 0; i < 2; ++i) {
          const WheelState& w = *wheels[i].first;
          const double mu = wheels[i].second;
          ++checked;
          EXPECT_NEAR(w.adhesion_fraction, lambdas[i], 1e-6) << "vx " << vx << " R " << radius << " wheel " << i;
          EXPECT_NEAR(w.mu_potential_mz, mu, 0.01 * mu) << "vx " << vx << " lambda " << lambdas[i] << " wheel " << i;
          EXPECT_NEAR(w.mu_potential_fy, mu, 0.01 * mu) << "vx " << vx << " lambda " << lambdas[i] << " wheel " << i;
          EXPECT_NEAR(w.mu_potential, mu, 0.01 * mu) << "vx " << vx << " lambda " << lambdas[i] << " wheel " << i;
          EXPECT_TRUE(has(w.flags, Flag::measurement_accepted)) << "lambda " << lambdas[i];
          EXPECT_EQ(w.flags & kBlockingFlags, 0u);
          EXPECT_NEAR(w.mu_available, mu - w.mu_used, 0.01 * mu);
        }
      }
    }
  }
  EXPECT_EQ(checked, 3 * 2 * 9 * 2);
}

TEST(ClosedLoop, ASampleWhoseUpperEndIsUnboundedIsOnlyALowerBound) {
  // docs/method.md 6: with the bundled sigma_Mz (4 N m) a trail one sigma longer than at
  // lambda 0.9 is already full adhesion, so the sample says "mu at least ..." and nothing more:
  // the fusion does not take it as a value, while mu_potential_lower still uses it.
  EstimatorConfig c = default_config();
  c.estimator.input_std = load_config(kDefault).estimator.input_std;
  const auto [mu_fl, mu_fr] = tyrefric::testing::mu_for_adhesion(c, 12.0, 40.0, 0.9, 0.9);
  tyrefric::testing::CorneringTruth truth;
  SensorSample s = tyrefric::testing::steady_cornering(c, 0.0, 12.0, 40.0, mu_fl, mu_fr, &truth);
  ASSERT_TRUE(truth.feasible);
  FrictionEstimator est(c);
  FrictionState st;
  for (int k = 0; k < 50; ++k) {
    s.t = k * kDt;
    st = est.step(s);
  }
  EXPECT_NEAR(st.fl.adhesion_fraction, 0.9, 1e-6);
  EXPECT_EQ(st.fl.flags & kBlockingFlags, 0u);  // observable ...
  EXPECT_FALSE(has(st.fl.flags, Flag::measurement_accepted));  // ... but no value for the fusion
  EXPECT_EQ(st.fl.mu_potential, c.estimator.fusion.initial_mu);
  EXPECT_TRUE(has(st.fl.flags, Flag::estimate_invalid));
  EXPECT_GT(st.fl.mu_potential_lower, 0.0);
  EXPECT_LT(st.fl.mu_potential_lower, mu_fl);
}

TEST(ClosedLoop, AFreshEstimateIsValidOnlyAfterMinUpdatesSamples) {
  // docs/method.md 6: a few samples are not an average; the bundled min_updates is 30.
  const EstimatorConfig& c = default_config();
  const int n = c.estimator.fusion.min_updates;
  ASSERT_EQ(n, 30);
  const auto [mu_fl, mu_fr] = tyrefric::testing::mu_for_adhesion(c, 12.0, 40.0, 0.5, 0.5);
  SensorSample s = tyrefric::testing::steady_cornering(c, 0.0, 12.0, 40.0, mu_fl, mu_fr, nullptr);
  FrictionEstimator est(c);
  for (int k = 0; k < n + 5; ++k) {
    s.t = k * kDt;
    const FrictionState st = est.step(s);
    ASSERT_TRUE(has(st.fl.flags, Flag::measurement_accepted)) << k;
    EXPECT_EQ(has(st.fl.flags, Flag::estimate_invalid), k + 1 < n) << "sample " << k;
  }
}

TEST(ClosedLoop, LeftTurnPutsTheLeftTieRodInTensionAsInTheThesis) {
  // Thesis 4.3.2: turning counter-clockwise, the left tie rod is in tension, the right one in
  // compression; the aligning moments (caster and tyre) are clockwise (< 0) on both wheels.
  const EstimatorConfig& c = default_config();
  const SensorSample s = tyrefric::testing::steady_cornering(c, 0.0, 12.0, 40.0, 0.8, 0.8, nullptr);
  EXPECT_GT(s.tie_rod_force_fl, 0.0);
  EXPECT_LT(s.tie_rod_force_fr, 0.0);
  FrictionEstimator est(c);
  const FrictionState st = est.step(s);
  EXPECT_LT(st.fl.mz_caster, 0.0);
  EXPECT_LT(st.fl.mz_tyre, 0.0);
  EXPECT_LT(st.fr.mz_total, 0.0);
  EXPECT_GT(st.fl.trail, 0.0);
}

TEST(ClosedLoop, StepChangeOnOneWheelIsFollowedWithinTheConfiguredTime) {
  const EstimatorConfig& c = default_config();
  const double follow = c.estimator.fusion.follow_time_s;
  for (const auto& [before, after] : {std::pair{1.0, 0.5}, std::pair{0.5, 0.55}, std::pair{0.6, 1.0}}) {
    FrictionEstimator est(c);
    const double vx = 12.0, radius = 40.0, t_step = 3.0;
    FrictionState st;
    double t = 0.0;
    for (int k = 0; t < t_step + follow; ++k) {
      t = k * kDt;
      const double mu_fl = t < t_step ? before : after;
      tyrefric::testing::CorneringTruth truth;
      st = est.step(tyrefric::testing::steady_cornering(c, t, vx, radius, mu_fl, 0.9, &truth));
      ASSERT_TRUE(truth.feasible);
      if (t < t_step && t > t_step - 0.1) {
        EXPECT_NEAR(st.fl.mu_potential, before, 0.01 * before);
      }
    }
    EXPECT_NEAR(st.fl.mu_potential, after, 0.05 * std::fabs(after - before) + 1e-3) << before << " -> " << after;
    EXPECT_NEAR(st.fr.mu_potential, 0.9, 0.009);
  }
}

TEST(MirrorSymmetry, ClockwiseAndMirroredManoeuvreGiveMirroredWheels) {
  const EstimatorConfig& c = default_config();
  FrictionEstimator left_turn(c), right_turn(c);
  for (int k = 0; k < 200; ++k) {
    const double t = k * kDt, vx = 10.0 + 0.01 * k;
    const FrictionState a = left_turn.step(tyrefric::testing::steady_cornering(c, t, vx, 40.0, 0.8, 0.6, nullptr));
    const FrictionState b = right_turn.step(tyrefric::testing::steady_cornering(c, t, vx, -40.0, 0.6, 0.8, nullptr));
    const std::pair<const WheelState*, const WheelState*> pairs[2] = {{&a.fl, &b.fr}, {&a.fr, &b.fl}};
    for (const auto& [x, y] : pairs) {
      EXPECT_NEAR(x->fz, y->fz, 1e-6);
      EXPECT_NEAR(x->fy, -y->fy, 1e-6);
      EXPECT_NEAR(x->mz_total, -y->mz_total, 1e-6);
      EXPECT_NEAR(x->mz_caster, -y->mz_caster, 1e-6);
      EXPECT_NEAR(x->mz_tyre, -y->mz_tyre, 1e-6);
      EXPECT_NEAR(x->trail, y->trail, 1e-9);
      EXPECT_NEAR(x->mu_potential, y->mu_potential, 1e-9);
      EXPECT_NEAR(x->mu_potential_std, y->mu_potential_std, 1e-9);
      EXPECT_NEAR(x->caster, y->caster, 1e-12);
      EXPECT_NEAR(x->kingpin, y->kingpin, 1e-12);
      EXPECT_EQ(x->flags, y->flags);
    }
    EXPECT_NEAR(a.vehicle.slip_angle_front, -b.vehicle.slip_angle_front, 1e-12);
    EXPECT_NEAR(a.vehicle.vy, -b.vehicle.vy, 1e-12);
  }
}

TEST(Estimator, UnobservableStretchHoldsWithGrowingUncertaintyAndResetReturns) {
  const EstimatorConfig& c = default_config();
  FrictionEstimator est(c);
  FrictionState st;
  for (int k = 0; k < 300; ++k) st = est.step(tyrefric::testing::steady_cornering(c, k * kDt, 12.0, 40.0, 0.7, 0.7, nullptr));
  const double mu = st.fl.mu_potential, sd = st.fl.mu_potential_std;
  // Straight driving: no lateral force, not observable.
  SensorSample straight = tyrefric::testing::steady_cornering(c, 0.0, 12.0, 1e9, 0.7, 0.7, nullptr);
  for (int k = 300; k < 500; ++k) {
    straight.t = k * kDt;
    st = est.step(straight);
  }
  EXPECT_TRUE(has(st.fl.flags, Flag::insufficient_excitation));
  EXPECT_DOUBLE_EQ(st.fl.mu_potential, mu);
  EXPECT_GT(st.fl.mu_potential_std, sd);
  EXPECT_NEAR(st.fl.time_since_update, 2.0, 1e-9);
  est.reset();
  const FrictionState first = est.step(tyrefric::testing::steady_cornering(c, 0.0, 12.0, 1e9, 0.7, 0.7, nullptr));
  EXPECT_DOUBLE_EQ(first.fl.mu_potential, c.estimator.fusion.initial_mu);
  EXPECT_DOUBLE_EQ(first.fl.mu_potential_std, c.estimator.fusion.initial_std);
}

TEST(Estimator, FlagsForLowSpeedStaleAndOutOfRangeInputs) {
  const EstimatorConfig& c = default_config();
  FrictionEstimator est(c);
  SensorSample s = tyrefric::testing::steady_cornering(c, 0.0, 12.0, 40.0, 0.7, 0.7, nullptr);
  est.step(s);
  s.t = 0.01;
  s.stale_signals = signal_bit(Signal::tie_rod_force_fr);
  FrictionState st = est.step(s);
  EXPECT_FALSE(has(st.fl.flags, Flag::stale_input));
  EXPECT_TRUE(has(st.fr.flags, Flag::stale_input));
  s.stale_signals = 0;
  s.age_s[static_cast<int>(Signal::yaw_rate)] = 0.5;
  s.t = 0.02;
  st = est.step(s);
  EXPECT_TRUE(has(st.fl.flags, Flag::stale_input) && has(st.fr.flags, Flag::stale_input));
  EXPECT_TRUE(has(st.vehicle.flags, Flag::stale_input));
  s.age_s = {};
  s.t = 1.0;  // a gap longer than the timeout
  EXPECT_TRUE(has(est.step(s).fl.flags, Flag::stale_input));
  s.t = 1.01;
  s.arm_angle_fl = 1.0;  // 57 deg: outside the sensor's +/-45 deg
  st = est.step(s);
  EXPECT_TRUE(has(st.fl.flags, Flag::input_out_of_range));
  EXPECT_TRUE(has(st.fr.flags, Flag::wheel_load_out_of_range));  // its Fy share depends on the other load
  s = tyrefric::testing::steady_cornering(c, 1.02, 3.0, 40.0, 0.7, 0.7, nullptr);
  st = est.step(s);
  EXPECT_TRUE(has(st.fl.flags, Flag::low_speed));
  EXPECT_FALSE(has(st.fl.flags, Flag::measurement_accepted));
}

TEST(Estimator, FullSlidingUsesTheFyRoute) {
  const EstimatorConfig& c = default_config();
  FrictionEstimator est(c);
  FrictionState st;
  // Choose the right wheel's mu so that its brush runs near lambda = 0.02 (Fy = mu Fz (1 - lambda^3)).
  tyrefric::testing::CorneringTruth truth;
  // Bisection on mu_fr (lambda grows with mu) for lambda_fr = 0.02.
  const double mu_fl = 1.0;
  double lo = 0.1, hi = 1.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    tyrefric::testing::steady_cornering(c, 0.0, 13.0, 40.0, mu_fl, mid, &truth);
    (truth.adhesion_fr < 0.02 ? lo : hi) = mid;
  }
  const double mu_fr = hi;
  SensorSample s = tyrefric::testing::steady_cornering(c, 0.0, 13.0, 40.0, mu_fl, mu_fr, &truth);
  for (int k = 0; k < 300; ++k) {
    s.t = k * kDt;
    st = est.step(s);
  }
  ASSERT_GT(truth.adhesion_fr, 0.0);
  ASSERT_LT(truth.adhesion_fr, c.estimator.adhesion_min);
  EXPECT_NEAR(st.fr.mu_potential, mu_fr, 0.01 * mu_fr);
  ASSERT_TRUE(truth.feasible);
  EXPECT_TRUE(has(st.fr.flags, Flag::full_sliding)) << st.fr.flags << " t " << st.fr.trail << " mz " << st.fr.mz_tyre << " lambda " << truth.adhesion_fr;
  EXPECT_EQ(st.fr.mu_potential_mz, 0.0);
  EXPECT_NEAR(st.fr.mu_potential_fy, st.fr.mu_used, 1e-12);
}

TEST(Estimator, NeverNaNForHostileInputs) {
  const EstimatorConfig& c = default_config();
  FrictionEstimator est(c);
  std::mt19937_64 rng(7);
  const double specials[] = {NAN, INFINITY, -INFINITY, 0.0, -0.0, 1e300, -1e300, 1e-300, 5e-324};
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 12);
  const auto value = [&](double scale) {
    const int k = pick(rng);
    return k < 9 ? specials[k] : scale * u(rng);
  };
  double t = 0.0;
  const SensorSample base = tyrefric::testing::steady_cornering(c, t, 12.0, 40.0, 0.7, 0.7, nullptr);
  for (int k = 0; k < 50000; ++k) {
    SensorSample s = base;
    t += (k % 97 == 0) ? -0.5 : 0.01;
    s.t = (k % 13 == 0) ? value(1e3) : t;
    double* fields[] = {&s.steering_wheel_angle, &s.ay, &s.yaw_rate, &s.vx_sensor, &s.vy_sensor,
                        &s.tie_rod_force_fl, &s.tie_rod_force_fr, &s.arm_angle_fl, &s.arm_angle_fr};
    const double scales[] = {10.0, 20.0, 2.0, 60.0, 10.0, 2e4, 2e4, 1.0, 1.0};
    for (int i = 0; i < 9; ++i) {
      if (pick(rng) < 4) *fields[i] = value(scales[i]);
    }
    s.age_s[pick(rng)] = value(1.0);
    const FrictionState st = est.step(s);
    ASSERT_TRUE(all_finite(st)) << "sample " << k;
    ASSERT_GE(st.fl.mu_potential_std, 0.0);
  }
}

TEST(Fusion, ConvergesHoldsGatesAndReacquires) {
  FusionConfig cfg;
  cfg.initial_mu = 1.0, cfg.initial_std = 0.5, cfg.process_noise_per_sqrt_s = 0.05, cfg.outlier_gate_sigma = 4.0;
  cfg.follow_time_s = 1.0, cfg.min_std = 0.0;
  FrictionFusion f(cfg);
  for (int k = 0; k < 200; ++k) f.step(0.01, true, 0.8, 0.05);
  EXPECT_NEAR(f.mean(), 0.8, 1e-6);
  const double sd = f.std();
  // One gross outlier is rejected.
  EXPECT_EQ(f.step(0.01, true, 3.0, 0.05), FusionOutcome::rejected);
  EXPECT_NEAR(f.mean(), 0.8, 1e-6);
  // Unobservable: hold, variance grows by q^2 dt.
  const double var = f.std() * f.std();
  EXPECT_EQ(f.step(2.0, false, 0.0, 0.0), FusionOutcome::predicted_only);
  EXPECT_NEAR(f.std() * f.std(), var + 0.05 * 0.05 * 2.0, 1e-12);
  EXPECT_GT(f.std(), sd);
  // A persistent jump beyond the gate is adopted after follow_time/2.
  FrictionFusion g(cfg);
  for (int k = 0; k < 200; ++k) g.step(0.01, true, 1.0, 0.01);
  int steps = 0;
  FusionOutcome o = FusionOutcome::rejected;
  while (o != FusionOutcome::reacquired && steps < 1000) {
    o = g.step(0.01, true, 0.3, 0.01);
    ++steps;
  }
  EXPECT_EQ(o, FusionOutcome::reacquired);
  EXPECT_NEAR(steps * 0.01, 0.5, 0.011);
  EXPECT_NEAR(g.mean(), 0.3, 1e-12);
  g.reset();
  EXPECT_EQ(g.mean(), 1.0);
  EXPECT_EQ(g.std(), 0.5);
}

namespace {
// A fusion with the change detector (k = 0.5, h = 5) and neither random walk nor gain floor to
// speak of, converged on 0.8 with P ~ 0: the CUSUM sees z = innovation / sample sigma.
FusionConfig detector_config(double threshold = 5.0) {
  FusionConfig cfg;
  cfg.initial_mu = 1.0, cfg.initial_std = 0.5, cfg.process_noise_per_sqrt_s = 1e-6, cfg.outlier_gate_sigma = 4.0;
  cfg.follow_time_s = 1e4, cfg.min_std = 0.0, cfg.change_drift_sigma = 0.5, cfg.change_threshold_sigma = threshold;
  return cfg;
}
FrictionFusion converged_on_0_8(const FusionConfig& cfg) {
  FrictionFusion f(cfg);
  for (int k = 0; k < 2000; ++k) f.step(0.01, true, 0.8, 0.01);
  return f;
}
}  // namespace

TEST(Fusion, ChangeDetectorReopensOnAPersistentDriftInsideTheGate) {
  // Closed form (docs/method.md 6, change detector): converged with P ~ 0, samples 2 sigma away
  // give z = 2 each; with drift k = 0.5 the CUSUM reads 1.5, 3.0, 4.5, 6.0: the 4th exceeds h = 5.
  FrictionFusion f = converged_on_0_8(detector_config());
  ASSERT_NEAR(f.mean(), 0.8, 1e-6);
  std::vector<FusionOutcome> outcomes;
  for (int k = 0; k < 4; ++k) outcomes.push_back(f.step(0.01, true, 0.9, 0.05));
  EXPECT_EQ(outcomes[0], FusionOutcome::accepted);
  EXPECT_EQ(outcomes[2], FusionOutcome::accepted);
  EXPECT_EQ(outcomes[3], FusionOutcome::reopened);
  // Re-opened from the prior's variance, so that sample alone moves the estimate almost all the way.
  EXPECT_NEAR(f.mean(), 0.9, 0.1 * 0.01);
  EXPECT_NEAR(f.std(), 0.05, 0.001);  // as uncertain as that one sample, no longer 0.01/sqrt(2000)

  // Off (threshold 0): the same drift is only followed at the filter's own pace.
  FrictionFusion off = converged_on_0_8(detector_config(0.0));
  for (int k = 0; k < 100; ++k) EXPECT_EQ(off.step(0.01, true, 0.9, 0.05), FusionOutcome::accepted);
  EXPECT_LT(off.mean(), 0.81);
}

TEST(Fusion, ASingleSpikeDoesNotFireTheChangeDetector) {
  // z is capped at the gate (4): one spike adds 3.5 < h = 5, and samples on the estimate take
  // 0.5 off again each, so no number of isolated spikes a few samples apart re-opens it.
  FrictionFusion f = converged_on_0_8(detector_config());
  for (int spike = 0; spike < 20; ++spike) {
    EXPECT_EQ(f.step(0.01, true, 3.0, 0.05), FusionOutcome::rejected);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(f.step(0.01, true, 0.8, 0.05), FusionOutcome::accepted);
  }
  EXPECT_NEAR(f.mean(), 0.8, 1e-6);
}

TEST(Fusion, ModelFloorStartsAtTheFirstSamplesModelSigma) {
  // One sample must not look averaged: its model sigma (correlated) is the floor at once.
  FusionConfig cfg;
  cfg.initial_mu = 1.0, cfg.initial_std = 0.5, cfg.process_noise_per_sqrt_s = 0.1, cfg.outlier_gate_sigma = 4.0;
  cfg.follow_time_s = 0.5, cfg.min_std = 0.0;
  FrictionFusion f(cfg);
  EXPECT_EQ(f.step(0.005, true, 0.6, 0.1, 0.08), FusionOutcome::accepted);
  EXPECT_GE(f.std(), 0.08);
}

TEST(TrailLearner, LearnsTheZeroSlipTrailOfATyreLongerThanItsFootprint) {
  // The synthesised tyre behaves like a brush with a = 1.4 * footprint (a real tyre's t0 above
  // a_footprint/3). With the footprint the estimator is biased; once the learner has t0 from
  // gentle cornering (mu_used < 0.3, small slip) it recovers mu.
  EstimatorConfig truth_config = default_config();
  for (double& a : truth_config.tyre.footprint.values) a *= 1.4;
  EstimatorConfig c = default_config();
  // The bundled sigma_Mz: the gentle corners' samples then bound mu only from below, so the
  // fused mu that corrects them to zero slip stays at the prior (1, the truth) while t0 is learned.
  c.estimator.input_std = load_config(kDefault).estimator.input_std;
  c.estimator.trail_learner.enabled = true;
  c.estimator.trail_learner.min_samples = 30.0;
  c.estimator.trail_learner.fz_bin_edges.clear();
  for (double edge = 2000.0; edge <= 7000.0; edge += 250.0) c.estimator.trail_learner.fz_bin_edges.push_back(edge);
  FrictionEstimator learning(c), plain(default_config());
  double t = 0.0;
  // Gentle cornering both ways over a range of speeds (so of loads), mu = 1.
  for (double radius : {60.0, -60.0}) {
    for (double vx = 6.0; vx <= 13.0; vx += 0.25) {
      const SensorSample s0 = tyrefric::testing::steady_cornering(truth_config, 0.0, vx, radius, 1.0, 1.0, nullptr);
      for (int k = 0; k < 50; ++k, t += kDt) {
        SensorSample s = s0;
        s.t = t;
        learning.step(s);
      }
    }
  }
  // Now a harder corner inside the trained loads on a low-mu surface: lambda about 0.7.
  tyrefric::testing::CorneringTruth truth;
  SensorSample hard = tyrefric::testing::steady_cornering(truth_config, 0.0, 9.0, 40.0, 0.3, 0.3, &truth);
  ASSERT_TRUE(truth.feasible);
  FrictionState with, without;
  for (int k = 0; k < 300; ++k, t += kDt) {
    hard.t = t;
    with = learning.step(hard);
    without = plain.step(hard);

  }
  const tyre::ContactLength true_length(tyre::HalfLengthSource::footprint, truth_config.tyre.footprint);
  EXPECT_TRUE(has(with.fl.flags, Flag::half_length_learned));
  // Within 6 %: each bin averages samples over its 250 N and corrects them to zero slip with the
  // fused mu of the moment; the Fy route then keeps mu itself much closer (lambda ~ 0.7 here).
  EXPECT_NEAR(with.fl.half_contact_length, true_length.half_length(with.fl.fz).value,
              0.06 * true_length.half_length(with.fl.fz).value);
  EXPECT_NEAR(with.fl.mu_potential, 0.3, 0.01);
  EXPECT_NEAR(with.fr.mu_potential, 0.3, 0.01);
  // Without the learner the longer tyre reads as a different mu (or as unobservable).
  EXPECT_GT(std::fabs(without.fl.mu_potential - 0.3), 0.05);
}

TEST(ClosedLoop, LeverArmTableAndVerticalLoadMomentRoutes) {
  // The optional routes of docs/method.md 3: a lever table sampled from the geometry every 2.5 deg
  // and the Fz moment at C, both in the synthesis and in the estimator.
  EstimatorConfig c = default_config();
  c.estimator.vertical_load_moment.mode = geometry::VerticalLoadMoment::absolute;
  const geometry::TieRodGeometry rod(geometry::SteeringAxisGeometry(c.suspension_left, geometry::Side::left));
  std::vector<double> steer, arm;
  for (double d = -30.0; d <= 30.0; d += 2.5) steer.push_back(d * 3.14159265358979323846 / 180.0);
  for (double d = -20.0; d <= 20.0; d += 2.5) arm.push_back(d * 3.14159265358979323846 / 180.0);
  std::vector<std::vector<double>> lever(steer.size(), std::vector<double>(arm.size()));
  for (std::size_t i = 0; i < steer.size(); ++i)
    for (std::size_t j = 0; j < arm.size(); ++j) lever[i][j] = rod.pose(rod.axis_geometry().pose(arm[j]), steer[i]).lever_arm;
  c.lever_arm.emplace(steer, arm, lever);
  const auto [mu_fl, mu_fr] = tyrefric::testing::mu_for_adhesion(c, 12.0, -40.0, 0.5, 0.6);
  SensorSample s = tyrefric::testing::steady_cornering(c, 0.0, 12.0, -40.0, mu_fl, mu_fr, nullptr);
  FrictionEstimator est(c);
  FrictionState st;
  for (int k = 0; k < 200; ++k) {
    s.t = k * kDt;
    st = est.step(s);
  }
  EXPECT_NE(st.fl.mz_vertical, 0.0);
  EXPECT_NEAR(st.fl.mu_potential, mu_fl, 0.01 * mu_fl);
  EXPECT_NEAR(st.fr.mu_potential, mu_fr, 0.01 * mu_fr);
}

namespace {
// A fusion with a first update taken (updates() > 0) and the trail check's running mean at its
// slowest (follow_time 1e4 s): the check sums z minus about the first residual.
FrictionFusion with_trail_check(double contradiction, double threshold = 5.0) {
  FusionConfig cfg = detector_config(threshold);
  cfg.trail_contradiction_sigma = contradiction;
  FrictionFusion f(cfg);
  f.step(0.01, true, 0.8, 0.05);
  return f;
}
}  // namespace

TEST(Fusion, TrailCheckSumsTheChangeOfTheResidualNotItsLevel) {
  // Before the first update there is nothing to contradict.
  FusionConfig cfg = detector_config();
  cfg.trail_contradiction_sigma = 2.0;
  FrictionFusion fresh(cfg);
  EXPECT_EQ(fresh.check_trail(0.01, 3.0), FusionOutcome::predicted_only);

  // A steady model bias (z = 1.5 on every sample, under k = 2): never contradicted, never re-opened.
  FrictionFusion biased = with_trail_check(2.0);
  for (int k = 0; k < 500; ++k) ASSERT_EQ(biased.check_trail(0.01, 1.5), FusionOutcome::accepted) << k;
  // Steady beyond k: each sample is contradicted, but a level is no change: not re-opened.
  FrictionFusion far = with_trail_check(2.0);
  for (int k = 0; k < 500; ++k) ASSERT_EQ(far.check_trail(0.01, 2.5), FusionOutcome::rejected) << k;
  EXPECT_EQ(far.updates(), 1);

  // Closed form of a change: primed at z = 0, then z = 1.8 (< k = 2): the CUSUM (drift 0.5) reads
  // 1.3 (accepted), 2.6 and 3.9 (above k: rejected), 5.2 (above h = 5: re-opened).
  FrictionFusion f = with_trail_check(2.0);
  const double mean = f.mean();
  EXPECT_EQ(f.check_trail(0.01, 0.0), FusionOutcome::accepted);
  EXPECT_EQ(f.check_trail(0.01, 1.8), FusionOutcome::accepted);
  EXPECT_EQ(f.check_trail(0.01, 1.8), FusionOutcome::rejected);
  EXPECT_EQ(f.check_trail(0.01, 1.8), FusionOutcome::rejected);
  EXPECT_EQ(f.check_trail(0.01, 1.8), FusionOutcome::reopened);
  EXPECT_EQ(f.updates(), 0);
  EXPECT_GE(f.std(), 0.5);  // back at the prior's uncertainty
  EXPECT_EQ(f.mean(), mean);  // the check never moves the mean itself

  // Off (k = 0, h = 0): the same residuals are all accepted.
  FrictionFusion off = with_trail_check(0.0, 0.0);
  EXPECT_EQ(off.check_trail(0.01, 0.0), FusionOutcome::accepted);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(off.check_trail(0.01, 1.8), FusionOutcome::accepted);
}

TEST(Fusion, AContradictionHoldsUntilALaterSampleSetsALevel) {
  // docs/method.md 6, "Trail residual": the contradiction concerns the held value, so it stays
  // through samples that give no value and through a value taken on the contradicting sample.
  FrictionFusion f = with_trail_check(2.0);
  EXPECT_FALSE(f.contradicted());
  EXPECT_EQ(f.check_trail(0.01, 3.0), FusionOutcome::rejected);  // |z| 3 > k 2 (first residual: no CUSUM)
  EXPECT_EQ(f.step(0.01, true, 0.8, 0.05), FusionOutcome::accepted);  // a value on that same sample
  EXPECT_TRUE(f.contradicted());
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(f.step(0.01, false, 0.0, 0.0), FusionOutcome::predicted_only) << k;
    ASSERT_TRUE(f.contradicted()) << k;
  }
  // A residual within k (z 2: a change of -1 from the running mean 3, CUSUM 0.5) is not a level yet ...
  EXPECT_EQ(f.check_trail(0.01, 2.0), FusionOutcome::accepted);
  EXPECT_TRUE(f.contradicted());
  // ... the value taken on that sample is.
  EXPECT_EQ(f.step(0.01, true, 0.8, 0.05), FusionOutcome::accepted);
  EXPECT_FALSE(f.contradicted());
  // A reset starts a fresh estimate: nothing to contradict.
  EXPECT_EQ(f.check_trail(0.01, 4.0), FusionOutcome::rejected);
  f.reset();
  EXPECT_FALSE(f.contradicted());
}

TEST(Fusion, TheTrailOffsetIsTheResidualsRunningMeanAndRestartsWithTheEstimate) {
  // docs/method.md 6, "The estimate's upper end": where the samples lie, as a first-order mean of
  // the trail residuals in metres with time constant follow_time_s (closed form below). The
  // normalised residual stays 1 so that the trail CUSUM (which sums its change) never re-opens.
  FusionConfig cfg = detector_config(5.0);
  cfg.follow_time_s = 0.5;
  FrictionFusion f(cfg);
  EXPECT_EQ(f.check_trail(0.01, 1.0, 0.004), FusionOutcome::predicted_only);  // no estimate yet: nothing read
  EXPECT_FALSE(f.has_trail_offset());
  ASSERT_EQ(f.step(0.01, true, 0.8, 0.05), FusionOutcome::accepted);
  f.check_trail(0.01, 1.0, 0.004);
  ASSERT_TRUE(f.has_trail_offset());
  EXPECT_DOUBLE_EQ(f.trail_offset(), 0.004);  // the first residual starts the mean
  const double dt = 0.005, kappa = -std::expm1(-dt / cfg.follow_time_s);
  double expected = 0.004;
  for (int k = 0; k < 40; ++k) {
    ASSERT_NE(f.check_trail(dt, 1.0, -0.002), FusionOutcome::reopened) << k;
    expected += kappa * (-0.002 - expected);
  }
  EXPECT_NEAR(f.trail_offset(), expected, 1e-15);
  EXPECT_LT(f.trail_offset(), 0.004 - 0.1 * 0.006);  // it moved: the bound fails if nothing is summed
  f.reset();
  EXPECT_FALSE(f.has_trail_offset());
  EXPECT_EQ(f.trail_offset(), 0.0);
}

TEST(ClosedLoop, AChangeToATyreThatNoLongerSlidesMakesTheHeldEstimateUnknownAtOnce) {
  // docs/method.md 6, "Trail residual": converged at lambda 0.5, the left wheel's friction then
  // rises so far that it is almost fully adhering (lambda 0.98, beyond adhesion_max): its samples
  // give no value any more, so without the trail check the held 0.5-lambda estimate stays valid.
  // Its trail is now far longer than the estimate predicts: unknown on the first sample after.
  const auto run = [](double contradiction, double threshold) {
    EstimatorConfig c = default_config();
    c.estimator.fusion.trail_contradiction_sigma = contradiction;
    c.estimator.fusion.change_threshold_sigma = threshold;
    c.estimator.fusion.moment_jump_sigmas = 0.0;  // the trail check alone (the moment's jump would also catch it)
    const double vx = 12.0, radius = 40.0, t_step = 3.0;
    const auto before = tyrefric::testing::mu_for_adhesion(c, vx, radius, 0.5, 0.5);
    const auto after = tyrefric::testing::mu_for_adhesion(c, vx, radius, 0.98, 0.5);
    FrictionEstimator est(c);
    std::vector<bool> invalid_after;
    for (int k = 0; k * kDt < t_step + 0.05; ++k) {
      const double t = k * kDt;
      const double mu_fl = t < t_step ? before.first : after.first;
      const FrictionState st = est.step(tyrefric::testing::steady_cornering(c, t, vx, radius, mu_fl, before.second, nullptr));
      if (t < t_step && t > t_step - 0.1) {
        EXPECT_FALSE(has(st.fl.flags, Flag::estimate_invalid)) << t;
      }
      if (t >= t_step) invalid_after.push_back(has(st.fl.flags, Flag::estimate_invalid));
    }
    return invalid_after;
  };
  const std::vector<bool> on = run(2.0, 5.0);
  ASSERT_GE(on.size(), 3u);
  for (bool invalid : on) EXPECT_TRUE(invalid);
  const std::vector<bool> off = run(0.0, 0.0);  // the bound can fail: without the check it stays "valid"
  EXPECT_FALSE(off.front());
}

// docs/method.md 6, "Lower bounds as measurements": with a noisy tie-rod chain, the samples whose
// noise lengthened their trail have an unbounded upper end and give no value, so the fusion sees
// only the low tail and settles below the truth. Read against the estimate instead (the residual
// linearised there), they pull it back: the fused mean is nearer the truth than without them.
TEST(ClosedLoop, LinearisedLowerBoundsRemoveTheCensoredSamplesBias) {
  EstimatorConfig c = default_config();
  c.estimator.input_std.aligning_moment = 3.0;  // what the noise below gives
  // Only the left tie rod is noisy here: the other signals, held exactly, are not stuck sensors.
  c.estimator.monitors.input_health.enabled = false;
  // lambda 0.75: a trail 1.75 sigma longer is already full adhesion on a good share of the samples.
  const double vx = 12.0, radius = 40.0, lambda = 0.75;
  const auto [mu_fl, mu_fr] = tyrefric::testing::mu_for_adhesion(c, vx, radius, lambda, lambda);
  tyrefric::testing::CorneringTruth truth;
  const SensorSample clean = tyrefric::testing::steady_cornering(c, 0.0, vx, radius, mu_fl, mu_fr, &truth);
  ASSERT_TRUE(truth.feasible);
  const auto mean_error = [&](bool linearise, double* valid_share, double* accepted_share) {
    EstimatorConfig cfg = c;
    cfg.estimator.fusion.linearise_lower_bounds = linearise;
    FrictionEstimator est(cfg);
    std::mt19937 rng(7);
    // About 3 N m of Mz through a tie-rod lever arm of about 0.14 m.
    std::normal_distribution<double> noise(0.0, 3.0 / 0.14);
    double sum = 0.0;
    int n = 0, valid = 0, accepted = 0;
    for (int k = 0; k < 3000; ++k) {
      SensorSample s = clean;
      s.t = k * kDt;
      s.tie_rod_force_fl += noise(rng);
      const FrictionState st = est.step(s);
      if (k >= 1000) {
        sum += st.fl.mu_potential;
        ++n;
        valid += has(st.fl.flags, Flag::estimate_invalid) ? 0 : 1;
        accepted += has(st.fl.flags, Flag::measurement_accepted) ? 1 : 0;
      }
    }
    *valid_share = static_cast<double>(valid) / n;
    *accepted_share = static_cast<double>(accepted) / n;
    return sum / n - mu_fl;
  };
  double valid_dropped = 0.0, valid_linearised = 0.0, taken_dropped = 0.0, taken_linearised = 0.0;
  const double dropped = mean_error(false, &valid_dropped, &taken_dropped);
  const double linearised = mean_error(true, &valid_linearised, &taken_linearised);
  SCOPED_TRACE(::testing::Message() << "mu " << mu_fl << ": mean error dropped " << dropped << " (samples taken "
                                    << taken_dropped << ", valid " << valid_dropped << "), linearised " << linearised
                                    << " (" << taken_linearised << ", " << valid_linearised << ")");
  EXPECT_LT(taken_dropped, 0.9);    // a share of the samples are lower bounds only ...
  EXPECT_LT(dropped, -0.05);        // ... and without them the estimate sits in the low tail
  EXPECT_GT(taken_linearised, 0.99);
  EXPECT_LT(std::fabs(linearised), 0.2 * std::fabs(dropped));  // reading them against the estimate removes it
}

// docs/method.md 6, "A surface step": a tyre moment that leaves its last samples' mean at once is
// a surface changing under the wheel, so the held estimate is not printed as valid on that sample.
// Only the published validity changes: the forces, the estimate and its sigma are those of the
// same drive without the check, and a step below the threshold changes nothing.
TEST(ClosedLoop, AMomentJumpMakesThatSampleUnknownAndChangesNothingElse) {
  const double vx = 12.0, radius = 40.0, lambda = 0.5;
  const auto [mu_fl, mu_fr] = tyrefric::testing::mu_for_adhesion(default_config(), vx, radius, lambda, lambda);
  tyrefric::testing::CorneringTruth truth;
  const SensorSample clean = tyrefric::testing::steady_cornering(default_config(), 0.0, vx, radius, mu_fl, mu_fr, &truth);
  ASSERT_TRUE(truth.feasible);
  constexpr int kStep = 1500;
  // A step of the left tie-rod force at kStep (a moment step through the lever arm of about
  // 0.14 m), from then on; the run stops before the offset monitors would take it for a drift.
  const auto run = [&](double sigmas, double step_n) {
    EstimatorConfig c = default_config();
    c.estimator.fusion.moment_jump_sigmas = sigmas;
    c.estimator.fusion.trail_contradiction_sigma = 0.0;  // the jump check alone (the trail check also sees a step)
    FrictionEstimator est(c);
    std::vector<FrictionState> out;
    for (int k = 0; k <= kStep + 2; ++k) {
      SensorSample s = clean;
      s.t = k * kDt;
      if (k >= kStep) s.tie_rod_force_fl += step_n;
      out.push_back(est.step(s));
    }
    return out;
  };
  // input_std.aligning_moment is 0.5 N m here: the threshold is 3 * 0.5 * sqrt(1.2) = 1.64 N m.
  const std::vector<FrictionState> on = run(3.0, 20.0), off = run(0.0, 20.0), small = run(3.0, 5.0);
  const double jump = std::fabs(on[kStep].fl.mz_tyre - on[kStep - 1].fl.mz_tyre);
  ASSERT_GT(jump, 3.0 * 0.5 * std::sqrt(1.2));  // the step is a jump ...
  ASSERT_LT(std::fabs(small[kStep].fl.mz_tyre - small[kStep - 1].fl.mz_tyre), 1.0);  // ... and the small one is not
  ASSERT_FALSE(has(off[kStep - 1].fl.flags, Flag::estimate_invalid));  // valid before the step
  EXPECT_FALSE(has(on[kStep - 1].fl.flags, Flag::estimate_invalid));
  EXPECT_TRUE(has(on[kStep].fl.flags, Flag::estimate_invalid));    // unknown on the step's sample
  EXPECT_TRUE(has(on[kStep].fl.flags, Flag::moment_jump));         // and says why
  EXPECT_FALSE(has(on[kStep - 1].fl.flags, Flag::moment_jump));
  EXPECT_FALSE(has(off[kStep].fl.flags, Flag::estimate_invalid));  // which without the check was valid
  EXPECT_FALSE(has(small[kStep].fl.flags, Flag::estimate_invalid));
  EXPECT_FALSE(has(on[kStep].fr.flags, Flag::estimate_invalid));   // the other wheel's moment did not move
  for (std::size_t k = 0; k < on.size(); ++k) {
    for (const WheelState* w : {&on[k].fl, &on[k].fr, &small[k].fl, &off[k].fl}) {
      if (has(w->flags, Flag::moment_jump)) {
        ASSERT_TRUE(has(w->flags, Flag::estimate_invalid)) << k;
      }
    }
    ASSERT_FALSE(has(off[k].fl.flags, Flag::moment_jump)) << k;  // the check off: never
    for (const auto& [a, b] : {std::pair{on[k].fl, off[k].fl}, std::pair{on[k].fr, off[k].fr}}) {
      ASSERT_EQ(a.fy, b.fy) << k;
      ASSERT_EQ(a.mu_potential, b.mu_potential) << k;
      ASSERT_EQ(a.mu_potential_std, b.mu_potential_std) << k;
      const std::uint32_t published = bit(Flag::estimate_invalid) | bit(Flag::moment_jump);
      ASSERT_EQ(a.flags & ~published, b.flags & ~published) << k;
    }
  }
}
