// Tyre characteristic: the brush kind is brush_invert itself; the table kind inverts a
// trail-utilisation curve (here the brush's own closed form as a table, so the answer is
// known exactly); bad tables are rejected with messages naming the table and the problem.
#include "tyrefric/tyre/characteristic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace tyrefric::tyre;

namespace {

// The parabolic brush as a table: u = 1 - lambda^3, t = a lambda^3/(1 + lambda + lambda^2)
// (docs/method.md 5), sampled at `n` lambda values in [lambda_lo, 0.999].
CharacteristicCurve brush_curve(double load, double mu, double a, int n = 81, int sign = 0) {
  CharacteristicCurve c;
  c.load = load, c.mu = mu, c.fy_sign = sign;
  for (int i = n - 1; i >= 0; --i) {
    const double l = 0.02 + (0.999 - 0.02) * i / (n - 1);
    c.utilisation.push_back(1.0 - l * l * l);
    c.apparent_trail.push_back(a * l * l * l / (1.0 + l + l * l));
  }
  return c;
}

std::string table_error(const CharacteristicTableData& d) {
  try {
    TyreCharacteristic::table(d);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "";
}

}  // namespace

TEST(Characteristic, SecondSigmaIsASecondInversionsSigmaExactly) {
  // The estimator's model-error sigma comes from the first solution (one inversion, not two):
  // it must be bit for bit what inverting again with those sigmas reports, and change nothing else.
  CharacteristicTableData d;
  d.name = "brush table";
  d.curves = {brush_curve(2000.0, 0.5, 0.04), brush_curve(2000.0, 1.0, 0.045), brush_curve(6000.0, 0.5, 0.06),
              brush_curve(6000.0, 1.0, 0.065)};
  const InversionSigma sigma{20.0, 1.0, 50.0, 0.002};
  const InversionSigma second{60.0, 2.5, 0.0, 0.0};
  int compared = 0;
  for (const TyreCharacteristic& c : {TyreCharacteristic::brush(), TyreCharacteristic::table(d)})
    for (double mu : {0.3, 0.8, 1.1})
      for (double fz : {2500.0, 4500.0})
        for (double alpha_deg : {-6.0, -1.0, 0.0, 0.3, 1.0, 3.0, 8.0, 20.0}) {
          const auto f = brush_forward(mu, fz, 0.05, alpha_deg * M_PI / 180.0, 60000.0);
          const InversionLimits limits{};
          const auto one = c.invert(f.fy, f.mz, fz, 0.05, 0.0, sigma, limits, &second);
          const auto plain = c.invert(f.fy, f.mz, fz, 0.05, 0.0, sigma, limits);
          const auto again = c.invert(f.fy, f.mz, fz, 0.05, 0.0, second, limits);
          EXPECT_EQ(one.regime, plain.regime);
          EXPECT_EQ(one.adhesion_fraction, plain.adhesion_fraction);
          EXPECT_EQ(one.mu_potential_fy, plain.mu_potential_fy);
          EXPECT_EQ(one.mu_potential_std, plain.mu_potential_std);
          EXPECT_EQ(plain.mu_potential_second_std, 0.0);
          EXPECT_EQ(one.mu_potential_second_std, again.mu_potential_std) << "alpha " << alpha_deg << " deg";
          compared += one.mu_potential_second_std > 0.0;
        }
  EXPECT_GT(compared, 20);  // partial and full sliding of both kinds, not only zeros
}

TEST(Characteristic, BrushKindIsBrushInvertExactly) {
  const TyreCharacteristic brush = TyreCharacteristic::brush();
  EXPECT_EQ(brush.kind(), TyreCharacteristic::Kind::brush);
  const InversionSigma sigma{20.0, 1.0, 50.0, 0.002};
  int n = 0;
  for (double mu : {0.3, 0.8, 1.1})
    for (double fz : {2000.0, 4500.0})
      for (double alpha_deg : {-6.0, -1.0, 0.0, 0.3, 1.0, 3.0, 8.0, 20.0}) {
        const double alpha = alpha_deg * M_PI / 180.0;
        const auto f = brush_forward(mu, fz, 0.06, alpha, 60000.0);
        for (double fx : {0.0, 300.0}) {
          const auto a = brush.invert(f.fy, f.mz, fz, 0.06, fx, sigma);
          const auto b = brush_invert(f.fy, f.mz, fz, 0.06, fx, sigma);
          EXPECT_EQ(a.regime, b.regime);
          EXPECT_EQ(a.adhesion_fraction, b.adhesion_fraction);
          EXPECT_EQ(a.trail, b.trail);
          EXPECT_EQ(a.transition_point, b.transition_point);
          EXPECT_EQ(a.mu_potential_mz, b.mu_potential_mz);
          EXPECT_EQ(a.mu_potential_fy, b.mu_potential_fy);
          EXPECT_EQ(a.mu_used, b.mu_used);
          EXPECT_EQ(a.mu_available, b.mu_available);
          EXPECT_EQ(a.mu_potential_std, b.mu_potential_std);
          ++n;
        }
      }
  EXPECT_EQ(n, 96);
}

TEST(Characteristic, TableOfTheBrushRecoversMu) {
  // a grows with load; the table interpolates linearly between 2000 and 6000 N, and the
  // brush's t(u) is linear in a, so at 4000 N the truth is the brush with a = 0.05.
  CharacteristicTableData d;
  d.name = "brush table";
  d.curves = {brush_curve(2000.0, 1.0, 0.04), brush_curve(6000.0, 1.0, 0.06)};
  const auto table = TyreCharacteristic::table(d);
  EXPECT_EQ(table.max_mu_points(), 1u);
  int checked = 0;
  for (double mu : {0.3, 0.6, 1.0}) {
    for (double lambda : {0.2, 0.4, 0.6, 0.75, 0.9}) {
      const double fz = 4000.0, a = 0.05;
      const double alpha = std::atan((1.0 - lambda) * 3.0 * mu * fz / 60000.0);  // lambda = 1 - theta tan(alpha)
      const auto f = brush_forward(mu, fz, a, alpha, 60000.0);
      const auto r = table.invert(f.fy, f.mz, fz, a, 0.0, InversionSigma{10.0, 0.5, 0.0, 0.0});
      ASSERT_EQ(r.regime, InversionRegime::partial_sliding) << mu << " " << lambda;
      EXPECT_NEAR(r.mu_potential_fy, mu, 2e-4 * mu) << lambda;
      EXPECT_EQ(r.mu_potential_mz, r.mu_potential_fy);
      EXPECT_NEAR(r.adhesion_fraction, lambda, 2e-4);
      // The table's sigma equals the brush's Jacobian when a is exact (sigma.a = 0), to
      // the interpolation's accuracy of the slope.
      const auto b = brush_invert(f.fy, f.mz, fz, a, 0.0, InversionSigma{10.0, 0.5, 0.0, 0.0});
      EXPECT_NEAR(r.mu_potential_std, b.mu_potential_std, 0.02 * b.mu_potential_std) << lambda;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 15);
}

TEST(Characteristic, TableRegimes) {
  CharacteristicTableData d;
  d.curves = {brush_curve(4000.0, 1.0, 0.05)};
  const auto table = TyreCharacteristic::table(d);
  const InversionSigma s{};
  // |Fy| below min_lateral_force: not observable.
  EXPECT_EQ(table.invert(0.5, -0.01, 4000.0, 0.0, 0.0, s).regime, InversionRegime::full_adhesion);
  // Trail above the branch (u < 1 - 0.95^3): not observable.
  EXPECT_EQ(table.invert(100.0, -100.0 * 0.0166, 4000.0, 0.0, 0.0, s).regime, InversionRegime::full_adhesion);
  // Trail below the branch's end: full sliding, mu = mu_used.
  const auto fs = table.invert(3000.0, -3000.0 * 1e-9, 4000.0, 0.0, 0.0, s);
  EXPECT_EQ(fs.regime, InversionRegime::full_sliding);
  EXPECT_DOUBLE_EQ(fs.mu_potential_fy, 0.75);
  // Mz not opposing the slip.
  EXPECT_EQ(table.invert(2000.0, 5.0, 4000.0, 0.0, 0.0, s).regime, InversionRegime::inconsistent_sign);
  EXPECT_EQ(table.invert(NAN, 5.0, 4000.0, 0.0, 0.0, s).regime, InversionRegime::invalid_input);
  EXPECT_EQ(table.invert(100.0, 5.0, 0.0, 0.0, 0.0, s).regime, InversionRegime::invalid_input);
}

TEST(Characteristic, FixedPointSolvesTheMuDependence) {
  // Two friction levels whose curves differ (a = 0.04 at mu 0.5, 0.06 at mu 1.0, so at
  // mu = 0.75 the truth is a = 0.05): the fixed point must find the level itself.
  CharacteristicTableData d;
  d.curves = {brush_curve(4000.0, 0.5, 0.04), brush_curve(4000.0, 1.0, 0.06)};
  const auto table = TyreCharacteristic::table(d);
  EXPECT_EQ(table.max_mu_points(), 2u);
  for (double lambda : {0.3, 0.6, 0.85}) {
    const double mu = 0.75, fz = 4000.0;
    const double alpha = std::atan((1.0 - lambda) * 3.0 * mu * fz / 60000.0);
    const auto f = brush_forward(mu, fz, 0.05, alpha, 60000.0);
    const auto r = table.invert(f.fy, f.mz, fz, 0.0, 0.0, InversionSigma{});
    ASSERT_EQ(r.regime, InversionRegime::partial_sliding);
    EXPECT_NEAR(r.mu_potential_fy, mu, 1e-3) << lambda;
  }
}

TEST(Characteristic, TheSolveMeetsTheTableAndTheFixedPointToRoundOff) {
  // Whatever path the safeguarded Newton takes, its answer must be the table's own: at the
  // returned mu and u = 1 - lambda^3 the blended trail is the sample's t_app, and mu = |Fy|/(u Fz).
  // The joint Newton over u (mu = |Fy|/(u Fz) moving along) solves both at once, so both hold to
  // round-off (1e-10; the fixed point it replaced met them to its 1e-6 of mu). Two loads x two
  // friction levels, so every sample blends four curves and mu moves the blend.
  CharacteristicTableData d;
  d.curves = {brush_curve(2000.0, 0.5, 0.035), brush_curve(2000.0, 1.0, 0.045), brush_curve(6000.0, 0.5, 0.05),
              brush_curve(6000.0, 1.0, 0.065)};
  const auto table = TyreCharacteristic::table(d);
  int solved = 0;
  for (double fz : {2500.0, 3700.0, 5500.0}) {
    for (double mu : {0.55, 0.7, 0.95}) {
      for (double lambda : {0.15, 0.35, 0.55, 0.75, 0.9}) {
        const double alpha = std::atan((1.0 - lambda) * 3.0 * mu * fz / 60000.0);
        const auto f = brush_forward(mu, fz, 0.05, alpha, 60000.0);
        const auto r = table.invert(f.fy, f.mz, fz, 0.0, 0.0, InversionSigma{});
        if (r.regime != InversionRegime::partial_sliding) continue;
        const double l = r.adhesion_fraction, u = 1.0 - l * l * l, t = -f.mz / f.fy;
        EXPECT_NEAR(table.apparent_trail(u, fz, r.mu_potential_fy), t, 1e-10 * t) << fz << " " << mu << " " << lambda;
        EXPECT_NEAR(r.mu_potential_fy, std::fabs(f.fy) / (u * fz), 1e-10 * r.mu_potential_fy) << fz << " " << mu;
        ++solved;
      }
    }
  }
  EXPECT_GE(solved, 40);  // of 45: a few lie beyond the branch of the level they blend to
}

TEST(Characteristic, TheSolveIsTheRootOfTheTrailAtItsOwnFriction) {
  // An independent root: bisection of h(u) = T(u; Fz, |Fy|/(u Fz)) - t over u, T read through
  // apparent_trail() (the blend alone, no solver). Three friction levels a load, so the sample's
  // friction crosses a level (where dT/dmu jumps) and the solve must not mind the kink.
  CharacteristicTableData d;
  d.curves = {brush_curve(3000.0, 0.3, 0.030), brush_curve(3000.0, 0.6, 0.042), brush_curve(3000.0, 1.0, 0.050),
              brush_curve(5000.0, 0.3, 0.040), brush_curve(5000.0, 0.6, 0.055), brush_curve(5000.0, 1.0, 0.070)};
  const auto table = TyreCharacteristic::table(d);
  int compared = 0;
  for (double fz : {3400.0, 4600.0}) {
    for (double fy : {400.0, 900.0, 1500.0, -700.0, -1800.0}) {
      for (double trail : {0.006, 0.012, 0.02, 0.03}) {
        const double mz = -trail * fy;
        const auto r = table.invert(fy, mz, fz, 0.0, 0.0, InversionSigma{});
        if (r.regime != InversionRegime::partial_sliding) continue;
        const auto h = [&](double u) {
          const double mu = std::fabs(fy) / (u * fz);
          const double t = table.apparent_trail(u, fz, mu, fy < 0.0 ? -1 : 1);
          return t == 0.0 ? NAN : t - trail;  // 0: off the blended branch
        };
        const double l = r.adhesion_fraction, u_solved = 1.0 - l * l * l;
        // A bracket about the solution, narrowed by bisection to round-off.
        double a = u_solved * 0.95, c = std::fmin(u_solved * 1.05, 0.999);
        if (!(h(a) > 0.0 && h(c) < 0.0)) continue;
        for (int k = 0; k < 200 && c - a > 1e-15; ++k) (h(0.5 * (a + c)) > 0.0 ? a : c) = 0.5 * (a + c);
        const double mu_root = std::fabs(fy) / (0.5 * (a + c) * fz);
        EXPECT_NEAR(r.mu_potential_fy, mu_root, 1e-10) << fz << " " << fy << " " << trail;
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 15);
}

TEST(Characteristic, EachUtilisationIsReadOnItsOwnSegment) {
  // The trail drops steeply and gently in turn, so the monotone interpolant of one segment stays
  // between its two knots while a neighbour's, read there, would not: a segment found one off
  // shows. Equally spaced u (found by one multiplication) and the same knots with every interior u
  // moved by a fifth of a step in turn (not equally spaced: binary search).
  for (const bool equal : {true, false}) {
    CharacteristicCurve c;
    c.load = 4000.0, c.mu = 1.0, c.fy_sign = 0;
    const int n = 21;
    for (int k = 0; k < n; ++k) {
      const double shift = (equal || k == 0 || k == n - 1) ? 0.0 : (k % 2 ? 0.2 : -0.2);
      c.utilisation.push_back(0.04 * (k + 1 + shift));
      c.apparent_trail.push_back(0.05 - 0.002 * k - (k % 2 ? 0.0 : 0.0015 * k / n));
    }
    CharacteristicTableData d;
    d.curves = {c};
    const auto table = TyreCharacteristic::table(d);
    for (int k = 0; k + 1 < n; ++k) {
      const double u0 = c.utilisation[k], u1 = c.utilisation[k + 1];
      const double t0 = c.apparent_trail[k], t1 = c.apparent_trail[k + 1];
      EXPECT_NEAR(table.apparent_trail(u0, 4000.0, 1.0), t0, 1e-12) << equal << " knot " << k;
      for (double s : {1e-9, 0.25, 0.5, 0.75, 1.0 - 1e-9}) {
        const double t = table.apparent_trail(u0 + s * (u1 - u0), 4000.0, 1.0);
        EXPECT_LE(t, t0 + 1e-12) << equal << " segment " << k << " s " << s;
        EXPECT_GE(t, t1 - 1e-12) << equal << " segment " << k << " s " << s;
      }
    }
  }
}

TEST(Characteristic, BadTablesAreRejectedNamingTableAndProblem) {
  CharacteristicTableData d;
  d.name = "tyre.characteristic";
  EXPECT_EQ(table_error(d), "tyre.characteristic: no curves; expected at least one per load");

  CharacteristicCurve few = brush_curve(3000.0, 1.0, 0.05, 3);
  d.curves = {few};
  EXPECT_EQ(table_error(d),
            "tyre.characteristic: curve 0 (Fz = 3000 N, mu = 1, fy_sign = 0): too few points: 3, expected at least 4");

  CharacteristicCurve rising = brush_curve(3000.0, 1.0, 0.05, 10);
  for (std::size_t i = 0; i < rising.apparent_trail.size(); ++i) rising.apparent_trail[i] = 0.01 + 0.001 * i;
  d.curves = {rising};
  EXPECT_NE(table_error(d).find("tyre.characteristic: curve 0 (Fz = 3000 N, mu = 1, fy_sign = 0): apparent trail is "
                                "flat or non-monotonic over the whole range of u"),
            std::string::npos);

  CharacteristicCurve flat = brush_curve(3000.0, 1.0, 0.05, 10);
  for (auto& t : flat.apparent_trail) t = 0.02;
  d.curves = {flat};
  EXPECT_NE(table_error(d).find("flat or non-monotonic"), std::string::npos);

  CharacteristicCurve backwards = brush_curve(3000.0, 1.0, 0.05, 10);
  std::swap(backwards.utilisation[2], backwards.utilisation[3]);
  d.curves = {backwards};
  EXPECT_NE(table_error(d).find("utilisation is not strictly increasing at point 3"), std::string::npos);

  d.curves = {brush_curve(2000.0, 1.0, 0.04), brush_curve(5000.0, 1.0, 0.06)};
  d.required_load_min = 1500.0, d.required_load_max = 7000.0;
  EXPECT_EQ(table_error(d),
            "tyre.characteristic: loads 2000 ... 5000 N do not cover the required range 1500 ... 7000 N");
  d.required_load_min = 2000.0, d.required_load_max = 5000.0;
  EXPECT_NO_THROW(TyreCharacteristic::table(d));
  d.required_load_min = d.required_load_max = 0.0;

  d.curves = {brush_curve(2000.0, 1.0, 0.04, 81, 1), brush_curve(2000.0, 1.0, 0.04, 81, 0)};
  EXPECT_EQ(table_error(d), "tyre.characteristic: curves mix fy_sign 0 with +1/-1; expected all 0 or both +1 and -1");
  d.curves = {brush_curve(2000.0, 1.0, 0.04, 81, 1)};
  EXPECT_EQ(table_error(d), "tyre.characteristic: curves for fy_sign +1 only; a split table needs both +1 and -1");
  d.curves = {brush_curve(2000.0, 1.0, 0.04, 81, 1), brush_curve(3000.0, 1.0, 0.04, 81, -1)};
  EXPECT_EQ(table_error(d), "tyre.characteristic: the Fy > 0 and Fy < 0 curves are at different loads");
  d.curves = {brush_curve(2000.0, 1.0, 0.04), brush_curve(2000.0, 1.0, 0.05)};
  EXPECT_EQ(table_error(d), "tyre.characteristic: two curves at Fz = 2000 N with the same mu = 1 and Fy sign");
}

TEST(Characteristic, SigmaMatchesFiniteDifferencesOfTheInversion) {
  // sigma_mu = mu * |d ln mu / d x| * sigma_x for one input at a time; the derivative of the
  // inversion itself by central differences (load-dependent table: the dT/dFz term matters).
  CharacteristicTableData d;
  d.curves = {brush_curve(2000.0, 1.0, 0.04), brush_curve(6000.0, 1.0, 0.07)};
  const auto table = TyreCharacteristic::table(d);
  const double fz = 3500.0, fy = 2000.0, mz = -2000.0 * 0.012;
  auto mu_at = [&](double dfy, double dmz, double dfz) {
    return table.invert(fy + dfy, mz + dmz, fz + dfz, 0.0, 0.0, InversionSigma{}).mu_potential_fy;
  };
  const double mu = mu_at(0, 0, 0);
  ASSERT_GT(mu, 0.0);
  const double d_fy = (mu_at(0.5, 0, 0) - mu_at(-0.5, 0, 0)) / 1.0;
  const double d_mz = (mu_at(0, 0.01, 0) - mu_at(0, -0.01, 0)) / 0.02;
  const double d_fz = (mu_at(0, 0, 0.5) - mu_at(0, 0, -0.5)) / 1.0;
  const auto s_fy = table.invert(fy, mz, fz, 0.0, 0.0, InversionSigma{10.0, 0.0, 0.0, 0.0}).mu_potential_std;
  const auto s_mz = table.invert(fy, mz, fz, 0.0, 0.0, InversionSigma{0.0, 0.5, 0.0, 0.0}).mu_potential_std;
  const auto s_fz = table.invert(fy, mz, fz, 0.0, 0.0, InversionSigma{0.0, 0.0, 30.0, 0.0}).mu_potential_std;
  EXPECT_NEAR(s_fy, std::fabs(d_fy) * 10.0, 1e-3 * s_fy);
  EXPECT_NEAR(s_mz, std::fabs(d_mz) * 0.5, 1e-3 * s_mz);
  EXPECT_NEAR(s_fz, std::fabs(d_fz) * 30.0, 1e-3 * s_fz);
  EXPECT_GT(s_fz, 0.0);
}

TEST(Characteristic, PredictedTrailOfTheBrushIsItsClosedFormWithItsSlope) {
  // docs/method.md 5: t = a lambda^3/(1 + lambda + lambda^2), u = 1 - lambda^3; the slope
  // against a central difference of that closed form.
  const auto brush = TyreCharacteristic::brush();
  const double a = 0.06, fz = 4000.0, mu = 0.8;
  const auto closed = [&](double u) {
    const double l = std::cbrt(1.0 - u);
    return a * l * l * l / (1.0 + l + l * l);
  };
  for (double u : {0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    const TrailPrediction p = brush.predict_trail(u, fz, mu, a);
    ASSERT_TRUE(p.valid) << u;
    EXPECT_NEAR(p.trail, closed(u), 1e-15) << u;
    const double h = 1e-6;
    const double lo = std::max(0.0, u - h), hi = u + h;
    EXPECT_NEAR(p.d_du, (closed(hi) - closed(lo)) / (hi - lo), 1e-6 * a) << u;
  }
  EXPECT_NEAR(brush.predict_trail(0.0, fz, mu, a).trail, a / 3.0, 1e-15);  // full adhesion
  const TrailPrediction beyond = brush.predict_trail(1.2, fz, mu, a);      // sliding: no trail, flat
  EXPECT_TRUE(beyond.valid);
  EXPECT_EQ(beyond.trail, 0.0);
  EXPECT_EQ(beyond.d_du, 0.0);
  EXPECT_FALSE(brush.predict_trail(0.5, fz, mu, 0.0).valid);   // no half length
  EXPECT_FALSE(brush.predict_trail(0.5, 0.0, mu, a).valid);    // no load
  EXPECT_FALSE(brush.predict_trail(NAN, fz, mu, a).valid);
}

TEST(Characteristic, PredictedTrailOfATableFollowsItsBranchAndRefusesBelowARisingPart) {
  // The brush as a table: on the branch the prediction is the brush's closed form (at 4000 N,
  // half way between a = 0.04 and 0.06, t(u) is linear in a), to the interpolation's accuracy.
  CharacteristicTableData d;
  d.name = "brush table";
  d.curves = {brush_curve(2000.0, 1.0, 0.04), brush_curve(6000.0, 1.0, 0.06)};
  const auto table = TyreCharacteristic::table(d);
  const auto brush = TyreCharacteristic::brush();
  for (double u : {0.2, 0.5, 0.8}) {
    const TrailPrediction p = table.predict_trail(u, 4000.0, 0.7, 0.0);
    ASSERT_TRUE(p.valid) << u;
    const TrailPrediction b = brush.predict_trail(u, 4000.0, 0.7, 0.05);
    EXPECT_NEAR(p.trail, b.trail, 1e-5) << u;
    EXPECT_NEAR(p.d_du, b.d_du, 0.02 * std::fabs(b.d_du)) << u;
    EXPECT_DOUBLE_EQ(p.trail, table.apparent_trail(u, 4000.0, 0.7));
  }
  // A curve whose apparent trail first rises with u (residual torque) and then falls: below its
  // branch the trail is not a single-valued function of mu, so there is no prediction.
  CharacteristicCurve rising;
  rising.load = 4000.0, rising.mu = 1.0, rising.fy_sign = 0;
  rising.utilisation = {0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9};
  rising.apparent_trail = {0.002, 0.008, 0.012, 0.014, 0.011, 0.007, 0.002};
  CharacteristicTableData r;
  r.name = "rising table";
  r.curves = {rising};
  const auto with_rise = TyreCharacteristic::table(r);
  const auto branch = with_rise.observable_utilisation(4000.0, 1.0);
  EXPECT_NEAR(branch.lo, 0.3, 1e-12);
  EXPECT_FALSE(with_rise.predict_trail(0.2, 4000.0, 1.0, 0.0).valid);
  EXPECT_TRUE(with_rise.predict_trail(0.5, 4000.0, 1.0, 0.0).valid);
  const TrailPrediction past_end = with_rise.predict_trail(0.95, 4000.0, 1.0, 0.0);  // flat beyond hi
  EXPECT_TRUE(past_end.valid);
  EXPECT_NEAR(past_end.trail, 0.002, 1e-12);
  EXPECT_EQ(past_end.d_du, 0.0);
}

namespace {

// The brush curve with its slip angles: lambda = 1 - C tan|alpha| / (3 mu Fz) (docs/method.md 5),
// so tan|alpha| = 3 mu Fz (1 - lambda) / C at each point, lambda = (1 - u)^(1/3).
CharacteristicCurve with_slip_angles(CharacteristicCurve c, double stiffness) {
  for (double u : c.utilisation) {
    const double lambda = std::cbrt(1.0 - u);
    c.slip_angle.push_back(std::atan(3.0 * c.mu * c.load * (1.0 - lambda) / stiffness));
  }
  return c;
}

// The brush's force in closed form [N], signed like alpha.
double brush_force(double alpha, double fz, double mu, double stiffness) {
  const double x = stiffness * std::fabs(std::tan(alpha)) / (3.0 * mu * fz);
  const double lambda = x >= 1.0 ? 0.0 : 1.0 - x;
  return std::copysign(mu * fz * (1.0 - lambda * lambda * lambda), alpha);
}

}  // namespace

TEST(Characteristic, ForceCurveOfABrushTableIsTheBrushForceLaw) {
  // Cornering stiffness in proportion to load (C = 15 Fz per rad): the brush's u then depends on
  // tan(alpha)/mu only, so the table's load blend and its friction similarity are exact up to the
  // linear interpolation between points and tan(alpha) ~ alpha.
  auto stiffness = [](double fz) { return 15.0 * fz; };
  CharacteristicTableData d;
  d.name = "brush force table";
  for (double fz : {2000.0, 6000.0})
    for (double mu : {0.5, 1.0}) d.curves.push_back(with_slip_angles(brush_curve(fz, mu, 0.05), stiffness(fz)));
  const TyreCharacteristic c = TyreCharacteristic::table(d);
  ASSERT_TRUE(c.has_force_curve());
  int compared = 0;
  for (double fz : {2000.0, 4000.0, 6000.0})
    for (double mu : {0.5, 0.7, 1.0, 1.3})  // on the curves, between them, beyond the table's mu range
      for (double alpha_deg : {-12.0, -4.0, -0.2, 0.05, 0.5, 1.5, 3.0, 6.0, 20.0}) {
        const double alpha = alpha_deg * M_PI / 180.0;
        const double expected = brush_force(alpha, fz, mu, stiffness(fz));
        EXPECT_NEAR(c.lateral_force(alpha, fz, mu), expected, 0.006 * mu * fz)
            << "Fz " << fz << " mu " << mu << " alpha " << alpha_deg << " deg";
        ++compared;
      }
  EXPECT_EQ(compared, 108);
  // Saturated beyond the curves' last point (the force peak), zero at zero slip.
  EXPECT_NEAR(c.lateral_force(0.5, 4000.0, 0.8), 0.8 * 4000.0, 1e-3 * 3200.0);
  EXPECT_EQ(c.lateral_force(0.0, 4000.0, 0.8), 0.0);
  // Bad input and a table without slip angles give no force (the split then uses the brush law).
  EXPECT_EQ(c.lateral_force(std::nan(""), 4000.0, 0.8), 0.0);
  EXPECT_EQ(c.lateral_force(0.05, -1.0, 0.8), 0.0);
  EXPECT_EQ(c.lateral_force(0.05, 4000.0, 0.0), 0.0);
  d.curves = {brush_curve(2000.0, 1.0, 0.05), brush_curve(6000.0, 1.0, 0.06)};
  const TyreCharacteristic plain = TyreCharacteristic::table(d);
  EXPECT_FALSE(plain.has_force_curve());
  EXPECT_EQ(plain.lateral_force(0.05, 4000.0, 0.8), 0.0);
  EXPECT_FALSE(TyreCharacteristic::brush().has_force_curve());
}

TEST(Characteristic, BadForceCurvesAreRejectedNamingTheCurve) {
  CharacteristicTableData d;
  d.name = "tyre.characteristic";
  const CharacteristicCurve good = with_slip_angles(brush_curve(3000.0, 1.0, 0.05, 10), 45000.0);
  d.curves = {good, brush_curve(5000.0, 1.0, 0.06, 10)};
  EXPECT_EQ(table_error(d),
            "tyre.characteristic: curve 1 (Fz = 5000 N, mu = 1, fy_sign = 0): slip_angle missing, but curve 0 has "
            "one; expected slip angles on every curve or on none");
  CharacteristicCurve short_one = good;
  short_one.slip_angle.pop_back();
  d.curves = {short_one};
  EXPECT_EQ(table_error(d),
            "tyre.characteristic: curve 0 (Fz = 3000 N, mu = 1, fy_sign = 0): slip_angle has 9 points but "
            "utilisation has 10");
  CharacteristicCurve backwards = good;
  std::swap(backwards.slip_angle[4], backwards.slip_angle[5]);
  d.curves = {backwards};
  EXPECT_NE(table_error(d).find("slip_angle is not strictly increasing at point 5"), std::string::npos);
  CharacteristicCurve degrees = good;
  degrees.slip_angle.back() = 12.0;  // degrees where radians belong
  d.curves = {degrees};
  EXPECT_NE(table_error(d).find("slip_angle[9] = 12: expected 0 < |alpha| < 1.5 rad"), std::string::npos);
}
