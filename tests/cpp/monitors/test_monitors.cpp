// Plausibility monitors on hand-made signal sequences. Every expected flag time is computed in
// the test from the configured times and the sample step (or, for the filters, from the
// closed-form first-order step response), never taken from a previous run.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "config/table_reader.hpp"
#include "estimator/monitors/config_reader.hpp"
#include "tyrefric/estimator/monitors/amplifier_reset.hpp"
#include "tyrefric/estimator/monitors/debounce.hpp"
#include "tyrefric/estimator/monitors/input_health.hpp"
#include "tyrefric/estimator/monitors/kinematic_consistency.hpp"
#include "tyrefric/estimator/monitors/left_right_consistency.hpp"
#include "tyrefric/estimator/monitors/longitudinal_slip.hpp"
#include "tyrefric/estimator/monitors/tie_rod_clipping.hpp"
#include "tyrefric/estimator/monitors/tie_rod_offset.hpp"
#include "tyrefric/estimator/monitors/tie_rod_trend.hpp"
#include "tyrefric/estimator/monitors/wheel_load_plausibility.hpp"
#include "tyrefric/tyre/brush.hpp"

namespace m = tyrefric::estimator::monitors;

namespace {

constexpr double kDt = 0.01;  // 100 Hz samples throughout
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Index of the first sample (0-based) on which `flag` is true, or -1.
int first_true(int n, const std::function<bool(int)>& flag) {
  for (int i = 0; i < n; ++i) {
    if (flag(i)) return i;
  }
  return -1;
}

}  // namespace

TEST(Debounce, RaisesAfterTheHoldTimeAndClearsAfterTheClearTime) {
  m::Debounce d(0.3, 0.2);
  // Condition true from sample 10: the clock starts at 0 there, so the flag rises 0.3/0.01 = 30
  // samples later (sample 40); false from sample 60: clears 0.2/0.01 = 20 samples later (80).
  int rise = -1, fall = -1;
  for (int i = 0; i < 120; ++i) {
    const bool was = d.active();
    const bool now = d.update(i >= 10 && i < 60, kDt);
    if (!was && now) rise = i;
    if (was && !now) fall = i;
  }
  EXPECT_EQ(rise, 40);
  EXPECT_EQ(fall, 80);
}

TEST(Debounce, ShortBlipsDoNotRaise) {
  m::Debounce d(0.1, 0.0);
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(d.update(i % 5 == 0, kDt)) << i;  // true for 0 s each time
}

// ---------------------------------------------------------------- tie-rod offset
namespace {
m::TieRodOffsetStatus straight(m::TieRodOffsetMonitor& mon, double force) {
  return mon.update(kDt, force, 20.0, 0.1, 0.005, 0.01);
}
}  // namespace

TEST(TieRodOffset, ConstantStraightLineForceIsTheOffsetAndIsCompensated) {
  m::TieRodOffsetConfig c;  // min_straight_time 0.5 s, threshold 60 N, limit 400 N
  m::TieRodOffsetMonitor mon(c);
  // Sample i has (i+1)*dt of straight time, so the offset is known from i = 0.5/0.01 - 1 = 49.
  const int known = first_true(200, [&](int) { return straight(mon, 150.0).offset_known; });
  EXPECT_EQ(known, 49);
  const auto s = straight(mon, 150.0);
  EXPECT_DOUBLE_EQ(s.offset, 150.0);  // the first straight sample initialises the tracker
  EXPECT_TRUE(s.compensated);
  EXPECT_FALSE(s.drift);
  EXPECT_NEAR(s.compensated_force, 0.0, 1e-9);
  // In a corner the learned offset is still subtracted but not updated.
  const auto corner = mon.update(kDt, 1150.0, 20.0, 4.0, 0.2, 0.5);
  EXPECT_FALSE(corner.straight);
  EXPECT_DOUBLE_EQ(corner.offset, 150.0);
  EXPECT_NEAR(corner.compensated_force, 1000.0, 1e-9);
}

TEST(TieRodOffset, SmallOffsetIsTrackedWithoutAFlag) {
  m::TieRodOffsetMonitor mon(m::TieRodOffsetConfig{});
  m::TieRodOffsetStatus s;
  for (int i = 0; i < 100; ++i) s = straight(mon, 30.0);
  EXPECT_TRUE(s.offset_known);
  EXPECT_FALSE(s.compensated);  // 30 N < 60 N threshold
  EXPECT_FALSE(s.drift);
  EXPECT_NEAR(s.compensated_force, 0.0, 1e-9);
}

TEST(TieRodOffset, OffsetStepWhileStraightRaisesDriftThenTracksIt) {
  m::TieRodOffsetConfig c;
  m::TieRodOffsetMonitor mon(c);
  for (int i = 0; i < 200; ++i) straight(mon, 0.0);  // 2 s at zero: offset 0, tracker in steady gain
  // Step of 250 N. The residual low-pass (tau_r = 0.1 s) crosses 60 N after about
  // -tau_r ln(1 - 60/250) = 0.027 s (the slow tracker, tau = 1 s, moves < 4 N by then), then the
  // persistence adds 0.2 s: the flag rises 0.23 s after the step, i.e. between samples 22 and 25.
  const double t_cross = -c.residual_time_constant_s * std::log(1.0 - c.flag_threshold / 250.0);
  const int expected = static_cast<int>(std::ceil((t_cross + c.residual_persistence_s) / kDt));
  const int rise = first_true(300, [&](int) { return straight(mon, 250.0).drift; });
  EXPECT_GE(rise, expected - 2);
  EXPECT_LE(rise, expected + 2);
  // The tracker follows 250 (1 - exp(-t/tau)); the residual 250 exp(-t/tau) falls below 60 N at
  // t = tau ln(250/60) = 1.43 s after the step; the residual low-pass lags a slow exponential by
  // about its time constant tau_r; the flag clears clear_s = 0.5 s later.
  const double t_clear = c.tracking_time_constant_s * std::log(250.0 / c.flag_threshold) +
                         c.residual_time_constant_s + c.clear_s;
  m::TieRodOffsetStatus s;
  int cleared = -1;
  for (int i = rise + 1; i < 500; ++i) {
    s = straight(mon, 250.0);
    if (!s.drift && cleared < 0) cleared = i;
  }
  ASSERT_GT(cleared, 0);
  EXPECT_NEAR(cleared * kDt, t_clear, 0.05);
  EXPECT_NEAR(s.offset, 250.0 * (1.0 - std::exp(-5.0 / c.tracking_time_constant_s)), 2.0);
  EXPECT_TRUE(s.compensated);
}

TEST(TieRodOffset, OffsetBeyondTheLimitIsAFaultAndNotCompensated) {
  m::TieRodOffsetMonitor mon(m::TieRodOffsetConfig{});
  m::TieRodOffsetStatus s;
  for (int i = 0; i < 60; ++i) s = straight(mon, 500.0);
  EXPECT_TRUE(s.drift);
  EXPECT_FALSE(s.compensated);
  EXPECT_DOUBLE_EQ(s.compensated_force, 500.0);
}

TEST(TieRodOffset, CorneringAndLowSpeedAreNotStraight) {
  m::TieRodOffsetMonitor mon(m::TieRodOffsetConfig{});
  for (int i = 0; i < 200; ++i) {
    EXPECT_FALSE(mon.update(kDt, 800.0, 20.0, 3.0, 0.1, 0.3).straight);
    EXPECT_FALSE(mon.update(kDt, 800.0, 2.0, 0.0, 0.0, 0.0).straight);  // below min_speed
    EXPECT_FALSE(mon.update(kDt, kNaN, 20.0, 0.0, 0.0, 0.0).straight);
  }
  EXPECT_FALSE(mon.status().offset_known);
  EXPECT_DOUBLE_EQ(mon.status().offset, 0.0);
  // invalidate() forgets a learned offset.
  for (int i = 0; i < 100; ++i) straight(mon, 100.0);
  EXPECT_TRUE(mon.status().offset_known);
  mon.invalidate();
  EXPECT_FALSE(straight(mon, 0.0).offset_known);
}

// ---------------------------------------------------------------- clipping
TEST(TieRodClipping, FlagsWithinTheMarginOfTheRangeAndHolds) {
  m::TieRodClippingConfig c;  // margin 0.2 V, hold 0.1 s
  m::TieRodClippingMonitor mon(c, 1000.0, 10.0);
  EXPECT_DOUBLE_EQ(mon.clip_force(), 9800.0);  // 1000 N/V * (10 - 0.2) V
  EXPECT_FALSE(mon.update(kDt, 9790.0));
  EXPECT_TRUE(mon.update(kDt, 9800.0));
  // After the last clipped sample the flag holds while the elapsed time <= 0.1 s: 10 samples.
  for (int k = 1; k <= 10; ++k) EXPECT_TRUE(mon.update(kDt, 3000.0)) << k;
  EXPECT_FALSE(mon.update(kDt, 3000.0));
  EXPECT_TRUE(mon.update(kDt, -9999.0));  // negative rail
  EXPECT_FALSE(m::TieRodClippingMonitor(c, 1000.0, 10.0).update(kDt, kNaN));
}

// ---------------------------------------------------------------- amplifier reset
TEST(AmplifierReset, ZeroOutputWhileCorneringIsAResetThenSettles) {
  m::AmplifierResetConfig c;  // min_duration 0.05 s, min |ay| 1 m/s^2, settle 0.2 s
  m::AmplifierResetMonitor mon(c, 10000.0 / 32768.0);
  EXPECT_NEAR(mon.zero_band(), 0.30518, 1e-5);  // one step of a 16-bit +/-10 kN chain
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(mon.update(kDt, 900.0, 4.0).active);
  // Held at zero from sample 0 of this block: detected when the held time reaches 0.05 s,
  // i.e. 5 samples after the first zero sample.
  int detected = -1;
  for (int i = 0; i < 30; ++i) {
    if (mon.update(kDt, 0.0, 4.0).active && detected < 0) detected = i;
  }
  EXPECT_EQ(detected, 5);
  const auto end = mon.update(kDt, 850.0, 4.0);
  EXPECT_TRUE(end.ended);
  EXPECT_TRUE(end.active);
  for (int k = 1; k <= 20; ++k) EXPECT_TRUE(mon.update(kDt, 850.0, 4.0).active) << k;  // settle 0.2 s
  EXPECT_FALSE(mon.update(kDt, 850.0, 4.0).active);
}

TEST(AmplifierReset, ZeroWhileStraightOrTooShortIsNotAReset) {
  m::AmplifierResetMonitor mon(m::AmplifierResetConfig{}, 0.3);
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(mon.update(kDt, 0.0, 0.2).active);  // no load expected
  EXPECT_FALSE(mon.update(kDt, 400.0, 4.0).active);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(mon.update(kDt, 0.1, 4.0).active);  // 0.03 s at zero
  EXPECT_FALSE(mon.update(kDt, 500.0, 4.0).ended);
}

// ---------------------------------------------------------------- wheel loads
namespace {
tyrefric::vehicle::VehicleParameters reference_car() {
  tyrefric::vehicle::VehicleParameters p;  // golf_mk5_variant.toml
  p.mass = 1590.0;
  p.yaw_inertia = 3156.6;
  p.cg_to_front_axle = 1.09;
  p.cg_to_rear_axle = 1.48;
  p.cg_height = 0.58;
  p.track_width = 1.60;
  p.front_roll_stiffness_share = 0.6;
  return p;
}
}  // namespace

TEST(WheelLoadPlausibility, ConsistentLoadsPassASaturatedSensorIsFlagged) {
  m::WheelLoadPlausibilityConfig c;  // tolerances 25 % of the static axle load, persistence 0.2 s
  m::WheelLoadPlausibilityMonitor mon(c, reference_car(), 1961.3, 6864.7);
  const double static_load = 1590.0 * 9.80665 * 1.48 / 2.57;  // 8979.3 N
  EXPECT_NEAR(mon.static_axle_load(), static_load, 1e-6);
  const double transfer = 1590.0 * 5.0 * 0.58 * 0.6 / 1.60;  // per wheel at ay = 5 m/s^2: 1729 N
  for (int i = 0; i < 100; ++i) {
    const auto s = mon.update(kDt, static_load / 2 - transfer, static_load / 2 + transfer, 5.0);
    EXPECT_FALSE(s.implausible);
    EXPECT_NEAR(s.sum_error, 0.0, 1e-6);
    EXPECT_NEAR(s.transfer_error, 0.0, 1e-6);
  }
  // The left arm-angle sensor saturates at its upper end (6900 N): sum error 6900 + 6219 - 8979
  // = 4140 N > 2245 N. Flag after 0.2 s / 0.01 s = 20 samples.
  const int rise = first_true(100, [&](int) {
    return mon.update(kDt, 6900.0, static_load / 2 + transfer, 5.0).implausible;
  });
  EXPECT_EQ(rise, 20);
  EXPECT_TRUE(mon.update(kDt, 6900.0, static_load / 2 + transfer, 5.0).left_out_of_range);
}

TEST(WheelLoadPlausibility, TransferAgainstTheMeasuredAyIsChecked) {
  m::WheelLoadPlausibilityMonitor mon(m::WheelLoadPlausibilityConfig{}, reference_car(), 1961.3, 6864.7);
  const double half = 1590.0 * 9.80665 * 1.48 / 2.57 / 2;
  // Right sum, but the load moved to the wrong side for ay = +6 (should go right):
  // transfer error = -2*2075 - 2*2075 = -8300 N.
  const double transfer = 1590.0 * 6.0 * 0.58 * 0.6 / 1.60;
  m::WheelLoadStatus s;
  for (int i = 0; i < 30; ++i) s = mon.update(kDt, half + transfer, half - transfer, 6.0);
  EXPECT_NEAR(s.transfer_error, -4.0 * transfer, 1e-6);
  EXPECT_TRUE(s.implausible);
}

// ---------------------------------------------------------------- left/right consistency
namespace {

// Both front tyres of a brush-model car at one slip angle (docs/method.md 5) and the estimator's
// view of them: the axle force split by load, per-sample mu from the inversion (docs/method.md 6).
struct AxleCase {
  m::WheelFrictionSample left, right;
  double fy_front = 0.0;
};

constexpr double kCp = 8.8e6;  // bristle stiffness [N/m^2]

AxleCase brush_axle(double mu_left, double mu_right, double alpha, double mz_left_scale = 1.0) {
  const double fz = 4000.0, a = 0.063;
  const double c_alpha = 2.0 * kCp * a * a;
  const auto l = tyrefric::tyre::brush_forward(mu_left, fz, a, alpha, c_alpha);
  const auto r = tyrefric::tyre::brush_forward(mu_right, fz, a, alpha, c_alpha);
  AxleCase out;
  out.fy_front = l.fy + r.fy;
  const double mz[2] = {l.mz * mz_left_scale, r.mz};
  m::WheelFrictionSample* w[2] = {&out.left, &out.right};
  for (int i = 0; i < 2; ++i) {
    const double fy_split = 0.5 * out.fy_front;  // equal loads: split by load is half each
    const auto inv = tyrefric::tyre::brush_invert(fy_split, mz[i], fz, a, 0.0, {});
    w[i]->fy = fy_split;
    w[i]->mz = mz[i];
    w[i]->fz = fz;
    w[i]->half_length = a;
    w[i]->adhesion_fraction = inv.adhesion_fraction;
    w[i]->mu_potential = inv.mu_potential_fy;
    w[i]->valid = inv.regime == tyrefric::tyre::BrushRegime::partial_sliding ||
                  inv.regime == tyrefric::tyre::BrushRegime::full_sliding;
  }
  return out;
}

m::LeftRightConsistencyConfig lr_config() {
  m::LeftRightConsistencyConfig c;
  c.bristle_stiffness = kCp;
  return c;
}

}  // namespace

TEST(LeftRightConsistency, HomogeneousSurfaceAgrees) {
  m::LeftRightConsistencyMonitor mon(lr_config(), 0.05);
  const AxleCase k = brush_axle(1.0, 1.0, 0.03);
  EXPECT_NEAR(k.left.mu_potential, 1.0, 1e-6);
  m::LeftRightStatus s;
  for (int i = 0; i < 300; ++i) s = mon.update(kDt, k.left, k.right, k.fy_front, 0.03);
  EXPECT_FALSE(s.disagreement);
  EXPECT_FALSE(s.mu_split);
  EXPECT_FALSE(s.inconsistent);
  EXPECT_NEAR(s.bristle_stiffness, kCp, 1e-3 * kCp);  // learned c_p = (3/2) K / |tan alpha| = c_p
}

TEST(LeftRightConsistency, ReSplitRecoversTheTrueSplitOfAMuSplit) {
  m::LeftRightConsistencyMonitor mon(lr_config(), 0.05);
  const double alpha = 0.03;
  const double fz = 4000.0, a = 0.063, c_alpha = 2.0 * kCp * a * a;
  const auto l = tyrefric::tyre::brush_forward(1.0, fz, a, alpha, c_alpha);
  const auto r = tyrefric::tyre::brush_forward(0.6, fz, a, alpha, c_alpha);
  double split = 0.0;
  const double ratio = mon.stiffness_ratio(l.mz, a, r.mz, a, l.fy + r.fy, alpha, &split);
  EXPECT_NEAR(ratio, 1.0, 1e-6);
  EXPECT_NEAR(split, l.fy / (l.fy + r.fy), 1e-6);
}

namespace {
// The re-split by plain bisection of its defining equations (docs/method.md 6: K = Fy / ((1 +
// lambda + lambda^2) a^2), the split where K_left = K_right; a sliding wheel's force interval):
// sixty halvings each, the reference for the monitor's faster root finder.
double bisect_k(double fy, double m, double a, double* lambda = nullptr) {
  if (!(fy > 0.0)) {
    if (lambda) *lambda = 1.0;
    return 0.0;
  }
  const double l = tyrefric::tyre::adhesion_from_trail(m / (fy * a));
  if (lambda) *lambda = l;
  return fy / ((1.0 + l + l * l) * a * a);
}

double bisected_ratio(double mz_left, double a_left, double mz_right, double a_right, double fy_front, double alpha,
                      double adhesion_min, double* split) {
  const double force = std::fabs(fy_front), tan_alpha = std::fabs(std::tan(alpha)), sign = fy_front > 0.0 ? 1.0 : -1.0;
  const double ml = std::fmax(0.0, -sign * mz_left), mr = std::fmax(0.0, -sign * mz_right);
  const double predicted = 2.0 / 3.0 * kCp * tan_alpha;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (bisect_k(mid * force, ml, a_left) - bisect_k((1.0 - mid) * force, mr, a_right) < 0.0 ? lo : hi) = mid;
  }
  *split = 0.5 * (lo + hi);
  double ll = 1.0, lr = 1.0;
  const double k = bisect_k(*split * force, ml, a_left, &ll);
  bisect_k((1.0 - *split) * force, mr, a_right, &lr);
  const bool sl = ll < adhesion_min, sr = lr < adhesion_min;
  if (!sl && !sr) return k / predicted;
  const auto interval = [force](double f_lo, double f_hi) {
    return force < f_lo ? force / f_lo : (force > f_hi ? force / f_hi : 1.0);
  };
  if (sl && sr) return interval(0.0, predicted * (a_left * a_left + a_right * a_right));
  const double m_carry = sl ? mr : ml, a_carry = sl ? a_right : a_left, a_slide = sl ? a_left : a_right;
  double flo = predicted * a_carry * a_carry, fhi = 3.0 * flo;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (flo + fhi);
    (bisect_k(mid, m_carry, a_carry) < predicted ? flo : fhi) = mid;
  }
  const double carried = 0.5 * (flo + fhi);
  return interval(carried, carried + predicted * a_slide * a_slide);
}
}  // namespace

TEST(LeftRightConsistency, ReSplitMatchesBisectionToRoundOff) {
  m::LeftRightConsistencyMonitor mon(lr_config(), 0.05);
  const double fz = 4000.0, c_alpha_base = 2.0 * kCp * 0.063 * 0.063;
  int checked = 0, sliding = 0;
  for (double alpha : {-0.06, -0.02, 0.012, 0.03, 0.05, 0.09})
    for (double mu_l : {0.2, 0.5, 1.0})
      for (double mu_r : {0.2, 0.6, 1.0})
        for (double a_r : {0.05, 0.063, 0.08})
          for (double bias : {0.7, 1.0, 1.3}) {
            const auto l = tyrefric::tyre::brush_forward(mu_l, fz, 0.063, alpha, c_alpha_base);
            const auto r = tyrefric::tyre::brush_forward(mu_r, fz * 0.8, a_r, alpha, 2.0 * kCp * a_r * a_r);
            double split = 0.0, split_ref = 0.0;
            const double ratio = mon.stiffness_ratio(bias * l.mz, 0.063, r.mz, a_r, l.fy + r.fy, alpha, &split);
            if (ratio < 0.0) continue;
            const double ref = bisected_ratio(bias * l.mz, 0.063, r.mz, a_r, l.fy + r.fy, alpha, 0.05, &split_ref);
            EXPECT_NEAR(split, split_ref, 1e-12) << alpha << " " << mu_l << " " << mu_r << " " << a_r << " " << bias;
            EXPECT_NEAR(ratio, ref, 1e-12 * std::fabs(ref)) << alpha << " " << mu_l << " " << mu_r << " " << a_r;
            ++checked;
            sliding += (l.regime == tyrefric::tyre::BrushRegime::full_sliding) !=
                       (r.regime == tyrefric::tyre::BrushRegime::full_sliding);
          }
  EXPECT_GT(checked, 400);
  EXPECT_GT(sliding, 20);  // the one-wheel-sliding branch (force interval) is covered too
}

TEST(LeftRightConsistency, MuSplitIsConsistentWithTheForceBalance) {
  m::LeftRightConsistencyConfig c = lr_config();
  m::LeftRightConsistencyMonitor mon(c, 0.05);
  const AxleCase k = brush_axle(1.0, 0.5, 0.03);
  ASSERT_GT(std::fabs(k.left.mu_potential - k.right.mu_potential), c.disagreement_threshold);
  // The filtered mus start at the first sample's values, so the disagreement holds from sample 0
  // and the flag rises after persistence_s = 0.5 s: sample 50.
  int rise = -1;
  m::LeftRightStatus s;
  for (int i = 0; i < 100; ++i) {
    s = mon.update(kDt, k.left, k.right, k.fy_front, 0.03);
    if (s.disagreement && rise < 0) rise = i;
  }
  EXPECT_EQ(rise, 50);
  EXPECT_TRUE(s.mu_split);
  EXPECT_FALSE(s.inconsistent);
  EXPECT_NEAR(s.stiffness_ratio, 1.0, 1e-6);
}

TEST(LeftRightConsistency, FullySlidingLowMuWheelIsStillAMuSplit) {
  m::LeftRightConsistencyMonitor mon(lr_config(), 0.05);
  const AxleCase k = brush_axle(1.0, 0.2, 0.05);  // right: theta |tan alpha| >= 1, full sliding
  m::LeftRightStatus s;
  for (int i = 0; i < 100; ++i) s = mon.update(kDt, k.left, k.right, k.fy_front, 0.05);
  EXPECT_TRUE(s.disagreement);
  EXPECT_TRUE(s.mu_split);
}

TEST(LeftRightConsistency, OneSidedAligningMomentBiasIsInconsistent) {
  m::LeftRightConsistencyMonitor mon(lr_config(), 0.05);
  // Homogeneous mu = 1, but the left aligning moment reads 30 % high (a tie-rod offset).
  const AxleCase k = brush_axle(1.0, 1.0, 0.05, 1.3);
  ASSERT_GT(std::fabs(k.left.mu_potential - k.right.mu_potential), 0.2);
  ASSERT_TRUE(k.left.valid && k.right.valid);
  m::LeftRightStatus s;
  for (int i = 0; i < 100; ++i) s = mon.update(kDt, k.left, k.right, k.fy_front, 0.05);
  // Hand check of the weakness the header states: a 30 % one-sided bias moves the common K by
  // about 5 % only (ratio 0.952), which is why the tolerance is 3 %.
  EXPECT_TRUE(s.disagreement);
  EXPECT_TRUE(s.inconsistent);
  EXPECT_FALSE(s.mu_split);
  EXPECT_GT(std::fabs(s.stiffness_ratio - 1.0), lr_config().force_balance_tolerance_fraction);
}

TEST(LeftRightConsistency, UnclassifiableDisagreementIsTreatedAsInconsistent) {
  m::LeftRightConsistencyMonitor mon(lr_config(), 0.05);
  const AxleCase k = brush_axle(1.0, 0.5, 0.03);
  m::LeftRightStatus s;
  // A kinematic slip angle below min_slip_angle: no classification possible.
  for (int i = 0; i < 100; ++i) s = mon.update(kDt, k.left, k.right, k.fy_front, 0.001);
  EXPECT_TRUE(s.disagreement);
  EXPECT_FALSE(s.classified);
  EXPECT_TRUE(s.inconsistent);
}

// ---------------------------------------------------------------- input health
TEST(InputHealth, FrozenChannelIsStuckWhileOthersMove) {
  m::InputHealthConfig c;  // stuck 0.5 s
  const double rates[3] = {100.0, 100.0, 100.0};
  m::InputHealthMonitor mon(c, rates, 3);
  // ch0 moves, ch1 moves until t = 1.0 s then freezes, ch2 constant from the start.
  int ch2_stuck = -1, ch1_stuck = -1;
  for (int i = 0; i < 200; ++i) {
    const double t = i * kDt;
    const double v[3] = {std::sin(t), i < 100 ? std::cos(t) : std::cos(0.99), 3.0};
    const auto s = mon.update(t, v);
    if ((s.stuck & 4u) && ch2_stuck < 0) ch2_stuck = i;
    if ((s.stuck & 2u) && ch1_stuck < 0) ch1_stuck = i;
    EXPECT_EQ(s.stuck & 1u, 0u);
    EXPECT_EQ(s.jump, 0u);
  }
  EXPECT_EQ(ch2_stuck, 50);        // unchanged for 50 steps of 0.01 s
  EXPECT_EQ(ch1_stuck, 99 + 50);   // last change at sample 99
}

TEST(InputHealth, EverythingConstantIsNotStuck) {
  const double rates[2] = {1.0, 1.0};
  m::InputHealthMonitor mon(m::InputHealthConfig{}, rates, 2);
  for (int i = 0; i < 200; ++i) {
    const double v[2] = {1.0, 2.0};
    EXPECT_EQ(mon.update(i * kDt, v).stuck, 0u);  // a car at rest
  }
}

TEST(InputHealth, ASignalThatStepsOnceDoesNotMakeTheOthersStuck) {
  // Noise-free data: everything constant, one channel steps at t = 1 s. The stepping channel is
  // not "alive" (it changed on 1 sample of 50), so nothing is stuck.
  const double rates[3] = {1e6, 1e6, 1e6};
  m::InputHealthMonitor mon(m::InputHealthConfig{}, rates, 3);
  for (int i = 0; i < 300; ++i) {
    const double v[3] = {1.0, 2.0, i < 100 ? 3.0 : 4.0};
    EXPECT_EQ(mon.update(i * kDt, v).stuck, 0u) << i;
  }
}

TEST(InputHealth, JumpBeyondThePhysicalRateIsFlaggedAndHeld) {
  m::InputHealthConfig c;  // rate window 0.02 s, jump hold 0.1 s
  const double rates[2] = {100.0, 100.0};
  m::InputHealthMonitor mon(c, rates, 2);
  // A 1.5 step over 0.01 s is within 100 * max(0.01, 0.02) = 2; a step of 2.5 is not.
  double x = 0.0;
  for (int i = 0; i < 10; ++i) {
    x += (i == 5) ? 1.5 : 0.01;
    const double v[2] = {x, std::sin(i * kDt)};
    EXPECT_EQ(mon.update(i * kDt, v).jump, 0u) << i;
  }
  int held = 0;
  for (int i = 10; i < 40; ++i) {
    x += (i == 10) ? 2.5 : 0.01;
    const double v[2] = {x, std::sin(i * kDt)};
    if (mon.update(i * kDt, v).jump & 1u) ++held;
  }
  EXPECT_EQ(held, 11);  // the jump sample and the 10 samples within 0.1 s after it
}

TEST(InputHealth, NaNBurstIsNeitherJumpNorStuck) {
  const double rates[2] = {10.0, 10.0};
  m::InputHealthMonitor mon(m::InputHealthConfig{}, rates, 2);
  for (int i = 0; i < 100; ++i) {
    const double t = i * kDt;
    const double burst = (i >= 40 && i < 60) ? kNaN : std::sin(t);  // 0.2 s of NaN
    const double v[2] = {burst, std::cos(t)};
    const auto s = mon.update(t, v);
    EXPECT_EQ(s.jump, 0u) << i;
    EXPECT_EQ(s.stuck, 0u) << i;
  }
}

TEST(InputHealth, TimeGoingBackwardsAndGapsAreFlagged) {
  m::InputHealthConfig c;  // max gap 0.05 s, hold 0.1 s
  const double rates[1] = {1.0};
  m::InputHealthMonitor mon(c, rates, 1);
  const double v[1] = {0.0};
  EXPECT_FALSE(mon.update(0.00, v).time_fault());
  EXPECT_FALSE(mon.update(0.01, v).time_fault());
  EXPECT_TRUE(mon.update(0.005, v).time_backwards);
  EXPECT_TRUE(mon.update(0.01, v).time_backwards);  // repeated stamp of the latest time
  // Held for 0.1 s of forward time after the last backwards stamp.
  EXPECT_TRUE(mon.update(0.10, v).time_backwards);
  EXPECT_FALSE(mon.update(0.111, v).time_backwards);
  EXPECT_TRUE(mon.update(0.30, v).time_gap);  // 0.189 s step
  EXPECT_TRUE(mon.update(0.34, v).time_gap);
  EXPECT_TRUE(mon.update(0.38, v).time_gap);   // 0.08 s after the gap
  EXPECT_FALSE(mon.update(0.42, v).time_fault());  // 0.12 s after: beyond the 0.1 s hold
}

// ---------------------------------------------------------------- longitudinal slip
TEST(LongitudinalSlip, WheelSpeedSlipAndDriveTorqueAreFlagged) {
  m::LongitudinalSlipConfig c;  // kappa 0.04, torque 200 N m, hold 0.3 s
  const double r_dyn = 0.305, tw = 1.60;
  m::LongitudinalSlipMonitor mon(c, r_dyn, tw);
  const double vx = 20.0, r = 0.3;
  const double v_left = vx - r * tw / 2, v_right = vx + r * tw / 2;  // 19.76, 20.24 m/s
  // Free rolling in a corner: each wheel at its own centre speed, no slip.
  auto s = mon.update(kDt, vx, r, v_left / r_dyn, v_right / r_dyn, kNaN);
  EXPECT_NEAR(s.slip_ratio_left, 0.0, 1e-12);
  EXPECT_NEAR(s.slip_ratio_right, 0.0, 1e-12);
  EXPECT_FALSE(s.slipping);
  // Had the yaw term been ignored the right wheel would read (20.24 - 20)/20 = 1.2 % slip only;
  // a 3 % traction slip on the left is below the threshold, 6 % above.
  EXPECT_FALSE(mon.update(kDt, vx, r, 1.03 * v_left / r_dyn, v_right / r_dyn, kNaN).slipping);
  s = mon.update(kDt, vx, r, 1.06 * v_left / r_dyn, v_right / r_dyn, kNaN);
  EXPECT_NEAR(s.slip_ratio_left, 0.06, 1e-12);
  EXPECT_TRUE(s.slipping);
  for (int k = 1; k <= 30; ++k) EXPECT_TRUE(mon.update(kDt, vx, r, v_left / r_dyn, v_right / r_dyn, kNaN).slipping);
  EXPECT_FALSE(mon.update(kDt, vx, r, v_left / r_dyn, v_right / r_dyn, kNaN).slipping);
  // Without wheel speeds the optional torque signal decides.
  EXPECT_FALSE(mon.update(kDt, vx, r, kNaN, kNaN, 150.0).slipping);
  EXPECT_TRUE(mon.update(kDt, vx, r, kNaN, kNaN, -350.0).slipping);  // braking
}

// ---------------------------------------------------------------- configuration
namespace {
m::MonitorsConfig parse(const std::string& text) {
  const toml::table doc = tyrefric::config::parse_string(text, "test");
  tyrefric::config::TableReader root(doc, "");
  auto est = root.table("estimator");
  return m::detail::read_monitors_config(est.table_if("monitors"));
}
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const tyrefric::ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace

TEST(MonitorsConfig, DefaultsWithoutTheSectionAndValuesInSI) {
  const m::MonitorsConfig d = parse("[estimator]\n");
  EXPECT_TRUE(d.tie_rod_offset.enabled);
  EXPECT_DOUBLE_EQ(d.tie_rod_offset.flag_threshold, 60.0);
  const m::MonitorsConfig c = parse(R"(
[estimator.monitors.tie_rod_offset]
flag_threshold_n = 80.0
straight_max_steering_wheel_angle_deg = 5.0
[estimator.monitors.left_right]
min_slip_angle_deg = 1.0
mu_split_blocks = true
[estimator.monitors.input_health]
arm_angle_max_rate_deg_s = 90.0
)");
  EXPECT_DOUBLE_EQ(c.tie_rod_offset.flag_threshold, 80.0);
  EXPECT_NEAR(c.tie_rod_offset.straight_max_steering_wheel_angle, 5.0 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(c.left_right.min_slip_angle, M_PI / 180.0, 1e-15);
  EXPECT_TRUE(c.left_right.mu_split_blocks);
  EXPECT_NEAR(c.input_health.arm_angle_max_rate, M_PI / 2.0, 1e-15);
}

TEST(MonitorsConfig, ErrorsNameTheKeyPathAndTheValue) {
  EXPECT_EQ(error_of("[estimator.monitors.tie_rod_offset]\nflag_threshold = 80.0\n"),
            "estimator.monitors.tie_rod_offset.flag_threshold: unknown key");
  EXPECT_EQ(error_of("[estimator.monitors.tie_rod_clipping]\nhold_s = -1\n"),
            "estimator.monitors.tie_rod_clipping.hold_s: expected a number in [0, 3600], got -1");
  EXPECT_EQ(error_of("[estimator.monitors.tie_rod_offset]\nflag_threshold_n = 500.0\n"),
            "estimator.monitors.tie_rod_offset.compensation_limit_n: expected a value >= flag_threshold_n "
            "(500.000000), got 400.000000");
  EXPECT_EQ(error_of("[estimator.monitors.bogus]\nx = 1\n"), "estimator.monitors.bogus: unknown key");
}

// ---------------------------------------------------------------- tie-rod trend in a corner
TEST(TieRodTrend, ForceFollowingAyIsNotADriftARampIs) {
  m::TieRodTrendConfig c;
  c.max_drift_rate = 150.0;  // the hand calculation below is for 150 N/s and 0.3 s
  c.persistence_s = 0.3;
  m::TieRodTrendMonitor coasting(c), drifting(c);
  // Coasting on a circle: ay falls from 6 m/s^2 as the speed decays, the force in proportion
  // (170 N per m/s^2): nothing to flag.
  int rise = -1;
  const int k_drift = 100;
  for (int k = 0; k < 300; ++k) {
    const double ay = 6.0 * std::exp(-0.1 * k * kDt);
    EXPECT_FALSE(coasting.update(kDt, 170.0 * ay, ay, 0.8)) << k;
    // Same corner plus a 400 N/s drift from sample 100.
    const double drift = k >= k_drift ? 400.0 * (k - k_drift) * kDt : 0.0;
    if (drifting.update(kDt, 170.0 * ay + drift, ay, 0.8) && rise < 0) rise = k;
  }
  // The rate through a low-pass and a second low-pass of its difference is
  // 400 (1 - e^(-x)(1 + x)), x = t/tau; it passes 150 N/s at e^(-x)(1 + x) = 0.625, x = 0.90
  // (0.18 s), then the persistence adds 0.3 s.
  double x = 0.9;
  for (int i = 0; i < 50; ++i) x -= (std::exp(-x) * (1 + x) - 0.625) / (-x * std::exp(-x));  // Newton
  const double expected = x * c.filter_time_constant_s + c.persistence_s;
  ASSERT_GT(rise, 0);
  EXPECT_NEAR((rise - k_drift) * kDt, expected, 0.04);
}

// ---------------------------------------------------------------- kinematic consistency
TEST(KinematicConsistency, YawRateBiasBreaksAyEqualsVxR) {
  m::KinematicConsistencyConfig c;  // tau 0.3 s, tolerance 0.25 + 0.02 |ay|, persistence 0.2 s
  m::KinematicConsistencyMonitor healthy(c), biased(c);
  const double vx = 15.0, r = 0.3, ay = vx * r;  // steady circle: ay = vx r, dvy/dt = 0
  const int k_bias = 100;
  int rise = -1;
  for (int k = 0; k < 300; ++k) {
    const double vy = -0.2;
    EXPECT_FALSE(healthy.update(kDt, ay, r, vx, vy)) << k;
    if (biased.update(kDt, ay, r + (k >= k_bias ? 0.05 : 0.0), vx, vy) && rise < 0) rise = k;
  }
  // Residual -vx 0.05 = -0.75 m/s^2 through the low-pass: crosses 0.25 + 0.02 * 4.5 = 0.34 at
  // t = -tau ln(1 - 0.535/0.75); the persistence adds 0.2 s.
  const double tol = c.abs_tolerance + c.rel_tolerance * ay;
  const double expected = -c.filter_time_constant_s * std::log(1.0 - tol / (vx * 0.05)) + c.persistence_s;
  ASSERT_GT(rise, 0);
  EXPECT_NEAR((rise - k_bias) * kDt, expected, 0.02);
}

TEST(KinematicConsistency, LateralVelocityChangeIsPartOfTheIdentity) {
  // Straight line, the car drifting sideways faster and faster: ay = dvy/dt with r = 0.
  m::KinematicConsistencyMonitor mon(m::KinematicConsistencyConfig{});
  for (int k = 0; k < 200; ++k) {
    const double t = k * kDt;
    EXPECT_FALSE(mon.update(kDt, 2.0, 0.0, 20.0, 2.0 * t)) << k;  // vy = 2 t, dvy/dt = 2 = ay
  }
}
