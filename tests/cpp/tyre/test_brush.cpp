// Brush model and inversion (docs/method.md 5-6) against the thesis' Table 2 and closed forms.
#include "tyrefric/tyre/brush.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "reference_data.hpp"

using namespace tyrefric::tyre;

TEST(Brush, ThesisTable2BothDirections) {
  const auto rows = tyrefric::testing::read_numeric_csv(tyrefric::testing::reference_path("adhesion_vs_trail.csv"));
  ASSERT_EQ(rows.size(), 11u);
  for (const auto& row : rows) {
    const double lambda = row[0], trail_over_a = row[1];
    EXPECT_NEAR(trail_over_length_from_adhesion(lambda), trail_over_a, 0.5e-4) << "lambda " << lambda;
    // The table is rounded to 4 decimals; its inverse is accurate to the slope times that rounding.
    const double exact = trail_over_length_from_adhesion(lambda);
    EXPECT_NEAR(adhesion_from_trail(exact), lambda, 1e-12) << "lambda " << lambda;
    if (lambda >= 0.3) {
      EXPECT_NEAR(adhesion_from_trail(trail_over_a), lambda, 0.5e-2);
    }
  }
}

// Reference root of l^3 - rho (1 + l + l^2) on [0, 1] by bisection in long double: independent
// of the solver, one halving per iteration to below a double's round-off.
static double bisected_adhesion(double rho) {
  // cbrt(rho) <= l <= cbrt(3 rho), since 1 <= 1 + l + l^2 <= 3: a bracket of relative width.
  const long double r = rho;
  long double lo = 0.99L * std::cbrt(r), hi = std::fmin(1.0L, 1.01L * std::cbrt(3.0L * r));
  for (int i = 0; i < 200; ++i) {
    const long double mid = 0.5L * (lo + hi);
    (mid * mid * mid - r * (1.0L + mid + mid * mid) < 0.0L ? lo : hi) = mid;
  }
  return static_cast<double>(0.5L * (lo + hi));
}

TEST(Brush, AdhesionFromTrailIsNewtonFastAndRoundOffExact) {
  // Over lambda (the thesis' operating range 0.8-0.9 included, where a Newton step that hit the
  // root exactly used to restart bisection: 57-59 evaluations) and over t/a itself.
  int worst = 0;
  const auto check = [&](double rho) {
    const detail::AdhesionSolution s = detail::solve_adhesion_from_trail(rho);
    const double ref = bisected_adhesion(rho);
    EXPECT_LE(std::fabs(s.adhesion_fraction - ref), 4.0 * std::numeric_limits<double>::epsilon() * ref)
        << "t/a " << rho;
    EXPECT_NEAR(s.adhesion_fraction, ref, 1e-12) << "t/a " << rho;
    worst = std::max(worst, s.iterations);
  };
  for (int i = 1; i < 2000; ++i) check(trail_over_length_from_adhesion(i / 2000.0));
  for (int i = 1; i < 2000; ++i) check(i / 6000.0);
  for (double rho : {1e-310, 1e-300, 1e-289, 1e-100, 1e-20, 1e-8, 1.0 / 3.0 - 1e-12, std::nextafter(1.0 / 3.0, 0.0)}) {
    check(rho);
  }
  EXPECT_LE(worst, 5) << "polynomial evaluations";
  EXPECT_EQ(adhesion_from_trail(trail_over_length_from_adhesion(0.85)),
            detail::solve_adhesion_from_trail(trail_over_length_from_adhesion(0.85)).adhesion_fraction);
  RecordProperty("worst_iterations", worst);
}

TEST(Brush, RoundTripRecoversMuOverGrid) {
  int checked = 0;
  for (double mu : {0.1, 0.3, 0.6, 0.9, 1.2})
    for (double fz : {1000.0, 3000.0, 5500.0, 8000.0})
      for (double a : {0.04, 0.07})
        for (double c_alpha : {30000.0, 90000.0})
          for (double lambda_target = 0.05; lambda_target <= 0.95 + 1e-12; lambda_target += 0.05) {
            // Choose alpha that gives the target adhesion: lambda = 1 - theta tan(alpha).
            const double theta = c_alpha / (3.0 * mu * fz);
            for (double sign : {1.0, -1.0}) {
              const double alpha = sign * std::atan((1.0 - lambda_target) / theta);
              const auto f = brush_forward(mu, fz, a, alpha, c_alpha);
              ASSERT_EQ(f.regime, BrushRegime::partial_sliding);
              EXPECT_NEAR(f.adhesion_fraction, lambda_target, 1e-12);
              EXPECT_GE(f.trail, 0.0);
              EXPECT_NEAR(f.mz, -f.trail * f.fy, 1e-9 * std::fabs(f.mz) + 1e-12);  // Mz = -t Fy
              InversionLimits limits;
              limits.adhesion_min = 0.049;  // keep the grid's end points inside partial sliding
              limits.adhesion_max = 0.951;
              const auto inv = brush_invert(f.fy, f.mz, fz, a, 0.0, InversionSigma{}, limits);
              ASSERT_EQ(inv.regime, BrushRegime::partial_sliding);
              EXPECT_NEAR(inv.mu_potential_mz, mu, 1e-9 * mu);
              EXPECT_NEAR(inv.mu_potential_fy, mu, 1e-9 * mu);
              EXPECT_NEAR(inv.mu_used + inv.mu_available, mu, 1e-9 * mu);
              ++checked;
            }
          }
  EXPECT_GT(checked, 1000);
}

TEST(Brush, InversionIndependentOfCorneringStiffness) {
  // Thesis Fig. 72: the same (Fy, Mz) pattern at different C_alpha gives the same mu.
  const double mu = 0.8, fz = 4000.0, a = 0.065;
  for (double c_alpha : {20000.0, 60000.0, 150000.0}) {
    const double alpha = std::atan(0.5 * 3.0 * mu * fz / c_alpha);  // lambda = 0.5
    const auto f = brush_forward(mu, fz, a, alpha, c_alpha);
    EXPECT_NEAR(f.adhesion_fraction, 0.5, 1e-12);
    const auto inv = brush_invert(f.fy, f.mz, fz, a, 0.0, InversionSigma{});
    EXPECT_NEAR(inv.mu_potential_mz, mu, 1e-12);
  }
}

TEST(Brush, AligningMomentPeakAtThreeQuarterAdhesion) {
  // |Mz|/(a Fz) = mu lambda^3 (1 - lambda): d/dlambda = 0 at lambda = 3/4, value 27/256 mu.
  const double mu = 0.9, fz = 4000.0, a = 0.06, c_alpha = 60000.0;
  double best = 0.0, best_lambda = 0.0;
  for (int i = 1; i < 200000; ++i) {
    const double alpha = 0.3 * i / 200000.0;
    const auto f = brush_forward(mu, fz, a, alpha, c_alpha);
    const double m = std::fabs(f.mz) / (a * fz);
    if (m > best) {
      best = m;
      best_lambda = f.adhesion_fraction;
    }
  }
  EXPECT_NEAR(best, 0.10547 * mu, 0.5e-5 * mu);
  EXPECT_NEAR(best, 27.0 / 256.0 * mu, 1e-8);
  EXPECT_NEAR(best_lambda, 0.75, 1e-4);
}

TEST(Brush, SignConventionsIso) {
  const auto left = brush_forward(1.0, 4000.0, 0.06, 0.02, 60000.0);
  EXPECT_GT(left.fy, 0.0);
  EXPECT_LT(left.mz, 0.0);  // opposes the slip
  const auto right = brush_forward(1.0, 4000.0, 0.06, -0.02, 60000.0);
  EXPECT_DOUBLE_EQ(right.fy, -left.fy);
  EXPECT_DOUBLE_EQ(right.mz, -left.mz);
  EXPECT_DOUBLE_EQ(right.trail, left.trail);
  const auto zero = brush_forward(1.0, 4000.0, 0.06, 0.0, 60000.0);
  EXPECT_EQ(zero.regime, BrushRegime::full_adhesion);
  EXPECT_DOUBLE_EQ(zero.trail, 0.06 / 3.0);
  EXPECT_DOUBLE_EQ(zero.transition_point, -0.06);
}

TEST(Brush, FullSlidingUsesForceRoute) {
  const double mu = 0.4, fz = 4000.0, a = 0.06;
  const auto f = brush_forward(mu, fz, a, 0.3, 60000.0);
  ASSERT_EQ(f.regime, BrushRegime::full_sliding);
  EXPECT_DOUBLE_EQ(f.fy, mu * fz);
  EXPECT_DOUBLE_EQ(f.mz, 0.0);
  EXPECT_DOUBLE_EQ(f.transition_point, a);
  const auto inv = brush_invert(f.fy, f.mz, fz, a, 0.0, InversionSigma{100.0, 5.0, 100.0, 0.002});
  EXPECT_EQ(inv.regime, BrushRegime::full_sliding);
  EXPECT_DOUBLE_EQ(inv.mu_potential_fy, inv.mu_used);
  EXPECT_DOUBLE_EQ(inv.mu_potential_mz, 0.0);
  EXPECT_NEAR(inv.mu_potential_std, mu * std::hypot(100.0 / 1600.0, 100.0 / 4000.0), 1e-12);
}

TEST(Brush, NearFullAdhesionNotObservable) {
  const double mu = 1.0, fz = 4000.0, a = 0.06, c_alpha = 60000.0;
  const double alpha = std::atan(0.02 * 3.0 * mu * fz / c_alpha);  // lambda = 0.98
  const auto f = brush_forward(mu, fz, a, alpha, c_alpha);
  const auto inv = brush_invert(f.fy, f.mz, fz, a, 0.0, InversionSigma{});
  EXPECT_EQ(inv.regime, BrushRegime::full_adhesion);
  EXPECT_DOUBLE_EQ(inv.mu_potential_fy, 0.0);
  EXPECT_DOUBLE_EQ(inv.mu_potential_std, 0.0);
}

TEST(Brush, TrailAboveLimitAndInconsistentSign) {
  const auto above = brush_invert(1000.0, -1000.0 * 0.03, 4000.0, 0.06, 0.0, InversionSigma{});  // t/a = 0.5
  EXPECT_EQ(above.regime, BrushRegime::trail_above_adhesion_limit);
  EXPECT_DOUBLE_EQ(above.adhesion_fraction, 1.0);
  const auto wrong = brush_invert(1000.0, +5.0, 4000.0, 0.06, 0.0, InversionSigma{});
  EXPECT_EQ(wrong.regime, BrushRegime::inconsistent_sign);
  EXPECT_DOUBLE_EQ(wrong.mu_potential_fy, 0.0);
}

TEST(Brush, InvalidInputsAreFlaggedNotNan) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& f : {brush_forward(nan, 1, 1, 0.1, 1), brush_forward(1, 0, 1, 0.1, 1),
                        brush_forward(1, 1, -1, 0.1, 1), brush_forward(1, 1, 1, 0.1, 0),
                        brush_forward(1, 1, 1, inf, 1)}) {
    EXPECT_EQ(f.regime, BrushRegime::invalid_input);
    EXPECT_EQ(f.fy, 0.0);
  }
  for (const auto& r : {brush_invert(nan, 1, 1, 1, 0, {}), brush_invert(1, 1, -3, 1, 0, {}),
                        brush_invert(1, 1, 1, 0, 0, {}), brush_invert(1, inf, 1, 1, 0, {}),
                        brush_invert(1, 1, 1, 1, nan, {})}) {
    EXPECT_EQ(r.regime, BrushRegime::invalid_input);
    EXPECT_TRUE(std::isfinite(r.mu_potential_std));
  }
  EXPECT_EQ(adhesion_from_trail(nan), 0.0);
  EXPECT_EQ(adhesion_from_trail(10.0), 1.0);
}

TEST(Brush, UncertaintyMatchesFiniteDifferences) {
  const double mu = 0.8, fz = 4200.0, a = 0.065, c_alpha = 70000.0;
  const double alpha = std::atan(0.3 * 3.0 * mu * fz / c_alpha);  // lambda = 0.7
  const auto f = brush_forward(mu, fz, a, alpha, c_alpha);
  const auto mu_of = [&](double fy, double mz, double fz_, double a_) {
    return brush_invert(fy, mz, fz_, a_, 0.0, {}).mu_potential_fy;
  };
  const double h = 1e-6;
  const double d_fy = (mu_of(f.fy * (1 + h), f.mz, fz, a) - mu_of(f.fy * (1 - h), f.mz, fz, a)) / (2 * h * f.fy);
  const double d_mz = (mu_of(f.fy, f.mz * (1 + h), fz, a) - mu_of(f.fy, f.mz * (1 - h), fz, a)) / (2 * h * f.mz);
  const double d_fz = (mu_of(f.fy, f.mz, fz * (1 + h), a) - mu_of(f.fy, f.mz, fz * (1 - h), a)) / (2 * h * fz);
  const double d_a = (mu_of(f.fy, f.mz, fz, a * (1 + h)) - mu_of(f.fy, f.mz, fz, a * (1 - h))) / (2 * h * a);
  const auto j = brush_log_mu_jacobian(f.fy, fz, a, f.adhesion_fraction);
  EXPECT_NEAR(j.d_fy * mu, d_fy, 1e-6 * std::fabs(d_fy));
  EXPECT_NEAR(j.d_mz * mu, d_mz, 1e-6 * std::fabs(d_mz));
  EXPECT_NEAR(j.d_fz * mu, d_fz, 1e-6 * std::fabs(d_fz));
  EXPECT_NEAR(j.d_half_length * mu, d_a, 1e-6 * std::fabs(d_a));
  const InversionSigma sigma{50.0, 2.0, 80.0, 0.001};
  const auto inv = brush_invert(f.fy, f.mz, fz, a, 0.0, sigma);
  const double expected = std::sqrt(std::pow(d_fy * 50.0, 2) + std::pow(d_mz * 2.0, 2) +
                                    std::pow(d_fz * 80.0, 2) + std::pow(d_a * 0.001, 2));
  EXPECT_NEAR(inv.mu_potential_std, expected, 1e-5 * expected);
}

TEST(Brush, SensitivitiesMatchFiniteDifferenceInMu) {
  // At constant alpha: perturb mu, observe Fy/Fz and |Mz|/(a Fz) (thesis Fig. 71).
  const double fz = 4000.0, a = 0.06, c_alpha = 60000.0, alpha = 0.03;
  for (double mu : {0.5, 0.8, 1.0}) {
    const auto f = brush_forward(mu, fz, a, alpha, c_alpha);
    if (f.regime != BrushRegime::partial_sliding) continue;
    const double h = 1e-6;
    const auto up = brush_forward(mu + h, fz, a, alpha, c_alpha);
    const auto dn = brush_forward(mu - h, fz, a, alpha, c_alpha);
    const auto s = brush_sensitivity(f.adhesion_fraction);
    EXPECT_NEAR(s.d_fy_over_fz_d_mu, (up.fy - dn.fy) / (2 * h * fz), 1e-6);
    EXPECT_NEAR(s.d_mz_over_afz_d_mu, (std::fabs(up.mz) - std::fabs(dn.mz)) / (2 * h * a * fz), 1e-6);
  }
}
