// step() allocates nothing on the heap: the global operator new of this test binary counts
// every allocation, and a million steps over valid, hostile and stale samples (with the online
// trail learner on) must not add a single one.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "closed_loop.hpp"
#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

#include "allocation_counter.hpp"  // the counting operator new (tests/cpp/support/)

using namespace tyrefric::estimator;

TEST(Allocations, AMillionStepsAllocateNothing) {
  EstimatorConfig c = load_config(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml");
  c.estimator.trail_learner.enabled = true;
  c.estimator.trail_learner.min_samples = 10.0;
  FrictionEstimator est(c);
  // Prepare every input before counting.
  const SensorSample cornering = tyrefric::testing::steady_cornering(c, 0.0, 12.0, 40.0, 0.7, 0.6, nullptr);
  const SensorSample gentle = tyrefric::testing::steady_cornering(c, 0.0, 20.0, 300.0, 1.0, 1.0, nullptr);
  const SensorSample low_mu = tyrefric::testing::steady_cornering(c, 0.0, 12.0, 40.0, 0.4, 0.4, nullptr);
#ifdef NDEBUG
  constexpr int kSteps = 1000000;
#else
  constexpr int kSteps = 20000;  // unoptimised builds (about 50x slower): fewer, to keep the test quick
#endif
  double checksum = 0.0;
  const long before = tyrefric::testing::allocation_count();
  for (int k = 0; k < kSteps; ++k) {
    const int phase = (k / 5000) % 4;
    SensorSample s = phase == 0 ? cornering : phase == 1 ? gentle : phase == 2 ? low_mu : cornering;
    s.t = k * 0.001;
    if (phase == 3) {
      if (k % 7 == 0) s.ay = NAN;
      if (k % 11 == 0) s.stale_signals = signal_bit(Signal::tie_rod_force_fl);
      if (k % 13 == 0) s.vx_sensor = 0.0;
      if (k % 17 == 0) s.tie_rod_force_fr = -s.tie_rod_force_fr;
      if (k % 19 == 0) s.t = INFINITY;
    }
    const FrictionState st = est.step(s);
    checksum += st.fl.mu_potential + st.fr.mu_potential;
  }
  const long after = tyrefric::testing::allocation_count();
  EXPECT_EQ(after - before, 0) << "allocations during " << kSteps << " steps";
  EXPECT_TRUE(std::isfinite(checksum));
  // The counter works: constructing an estimator allocates (its tables).
  const long c0 = tyrefric::testing::allocation_count();
  { FrictionEstimator other(c); }
  EXPECT_GT(tyrefric::testing::allocation_count(), c0);
}

TEST(Allocations, StepsWithTheCalibratedTableAllocateNothing) {
  const EstimatorConfig c =
      load_config(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant_calibrated.toml");
  ASSERT_EQ(c.tyre.characteristic, CharacteristicKind::table);
  FrictionEstimator est(c);
  const SensorSample cornering = tyrefric::testing::steady_cornering(c, 0.0, 12.0, 40.0, 0.7, 0.6, nullptr);
  const SensorSample gentle = tyrefric::testing::steady_cornering(c, 0.0, 20.0, 300.0, 1.0, 1.0, nullptr);
  const SensorSample right = tyrefric::testing::steady_cornering(c, 0.0, 12.0, -40.0, 0.5, 0.8, nullptr);
  constexpr int kSteps = 5000;  // the table inversion is slow unoptimised; the phases cover every path
  double checksum = 0.0;
  int observable = 0;
  const long before = tyrefric::testing::allocation_count();
  for (int k = 0; k < kSteps; ++k) {
    const int phase = (k / 625) % 4;
    SensorSample s = phase == 0 ? cornering : phase == 1 ? gentle : phase == 2 ? right : cornering;
    s.t = k * 0.001;
    if (phase == 3 && k % 7 == 0) s.tie_rod_force_fl = NAN;
    const FrictionState st = est.step(s);
    checksum += st.fl.mu_potential + st.fr.mu_potential;
    observable += has(st.fl.flags, Flag::measurement_accepted);
  }
  EXPECT_EQ(tyrefric::testing::allocation_count() - before, 0) << "allocations during " << kSteps << " steps";
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_GT(observable, 0);  // the table's inversion ran, not only the gates
}
