// The real-time calls (TyreCharacteristic::invert, MagicFormulaTyre::evaluate) must not
// allocate: count global operator new calls while they run (support/allocation_counter.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tyrefric/tyre/characteristic.hpp"
#include "tyrefric/tyre/magic_formula.hpp"
#include "allocation_counter.hpp"

using tyrefric::testing::allocation_count;

using namespace tyrefric::tyre;

TEST(NoAllocation, InvertAndEvaluate) {
  const auto tyre =
      MagicFormulaTyre::from_tir_file(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/pacejka2006_205_60R15.tir");
  CharacteristicTableData d;
  for (double fz : {2000.0, 6000.0})
    for (double mu : {0.5, 1.0}) {
      CharacteristicCurve c{fz, mu, 0, {}, {}, {}};
      for (int i = 0; i < 20; ++i) {
        const double l = 0.999 - 0.05 * i;
        c.utilisation.push_back(1.0 - l * l * l);
        c.apparent_trail.push_back(0.05 * l * l * l / (1.0 + l + l * l));
        c.slip_angle.push_back(std::atan(3.0 * mu * (1.0 - l) / 15.0));  // the brush's, C = 15 Fz per rad
      }
      d.curves.push_back(c);
    }
  const auto table = TyreCharacteristic::table(d);
  const auto brush = TyreCharacteristic::brush();
  double sink = 0.0;
  const long before = allocation_count();
  for (double a = -0.2; a < 0.2; a += 0.01) {
    const auto r = tyre.evaluate(a, 4000.0, 0.7);
    sink += table.invert(r.fy, r.mz, 4000.0, 0.05, 0.0, InversionSigma{10, 1, 10, 0}).mu_potential_fy;
    sink += brush.invert(r.fy, r.mz, 4000.0, 0.05, 0.0, InversionSigma{10, 1, 10, 0}).mu_potential_fy;
    sink += table.lateral_force(a, 4000.0, 0.7);  // the split's force curve, per sample
  }
  EXPECT_EQ(allocation_count() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
  // The counter does see allocations (so the check above can fail).
  volatile std::size_t n = 8;
  const long c0 = allocation_count();
  { std::vector<double> v(n); sink += static_cast<double>(v.size()); }
  EXPECT_GE(allocation_count() - c0, 1);
}
