// [tyre.characteristic] in the estimator configuration: kind = "brush" (default, the thesis'
// closed form) or kind = "table" (a calibrated T(u; Fz[, mu]), docs/characteristic.md). The
// loader names every bad key by its path, the table must cover the wheel-load sensor's valid
// range, and the per-wheel inversion uses exactly the configured characteristic.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "estimator/config_reader.hpp"
#include "pipeline/config_reader.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/wheel_inversion.hpp"
#include "tyrefric/tyre/brush.hpp"
#include "tyrefric/tyre/characteristic.hpp"

using namespace tyrefric;
using namespace tyrefric::estimator;

namespace {
const std::string kData = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/";
const std::string kDefault = kData + "golf_mk5_variant.toml";
const std::string kCalibrated = kData + "golf_mk5_variant_calibrated.toml";
constexpr double kG = 9.80665;

std::string error_of(const std::function<void(toml::table&)>& edit, std::string* key_path = nullptr) {
  toml::table doc = detail::read_config_document(kCalibrated);
  edit(doc);
  try {
    pipeline::detail::config_from_document(doc, "t", kData + "dbc");
  } catch (const ConfigError& e) {
    if (key_path) *key_path = e.key_path();
    return e.what();
  }
  return "<no error>";
}

toml::table& curve(toml::table& doc, std::size_t i) {
  return *(*doc["tyre"]["characteristic"]["curve"].as_array())[i].as_table();
}
}  // namespace

TEST(CharacteristicConfig, BrushIsTheDefaultAndTheBundledCalibratedFileIsATable) {
  const EstimatorConfig brush = load_config(kDefault);
  EXPECT_EQ(brush.tyre.characteristic, CharacteristicKind::brush);
  EXPECT_TRUE(brush.tyre.characteristic_table.curves.empty());
  EXPECT_EQ(make_characteristic(brush.tyre).kind(), tyre::TyreCharacteristic::Kind::brush);

  const EstimatorConfig c = load_config(kCalibrated);
  EXPECT_EQ(c.tyre.characteristic, CharacteristicKind::table);
  EXPECT_NE(c.tyre.characteristic_provenance.find("pacejka2006_205_60R15.tir"), std::string::npos);
  EXPECT_NE(c.tyre.characteristic_provenance.find("LTR = 0.5"), std::string::npos);
  EXPECT_EQ(c.tyre.characteristic_table.name, "tyre.characteristic");
  EXPECT_DOUBLE_EQ(c.tyre.characteristic_table.min_slope, 0.005);  // 0.01 for LTR = 1, halved with the trail
  // 6 loads x 3 friction levels x 2 Fy signs (the calibration keeps the mu axis and the sign split).
  ASSERT_EQ(c.tyre.characteristic_table.curves.size(), 36u);
  const auto& first = c.tyre.characteristic_table.curves.front();
  EXPECT_DOUBLE_EQ(first.load, 1900.0);
  EXPECT_EQ(first.fy_sign, 1);
  EXPECT_EQ(first.utilisation.size(), 41u);
  EXPECT_EQ(first.apparent_trail.size(), 41u);
  // Required loads: the wheel-load sensor's valid range, 200 ... 700 kg.
  EXPECT_DOUBLE_EQ(c.tyre.characteristic_table.required_load_min, 200.0 * kG);
  EXPECT_DOUBLE_EQ(c.tyre.characteristic_table.required_load_max, 700.0 * kG);
  const auto ch = make_characteristic(c.tyre);
  EXPECT_EQ(ch.kind(), tyre::TyreCharacteristic::Kind::table);
  EXPECT_EQ(ch.max_mu_points(), 3u);
  // Everything else is the default car's.
  EXPECT_DOUBLE_EQ(c.vehicle.mass, brush.vehicle.mass);
  EXPECT_DOUBLE_EQ(c.tyre.footprint.values.front(), brush.tyre.footprint.values.front());
}

TEST(CharacteristicConfig, KeyErrorsNameThePath) {
  std::string path;
  EXPECT_EQ(error_of([](toml::table& d) { d["tyre"]["characteristic"].as_table()->insert_or_assign("kind", "brushh"); }),
            "tyre.characteristic.kind: expected one of \"brush\", \"table\", got \"brushh\"");
  EXPECT_EQ(error_of([](toml::table& d) { d["tyre"]["characteristic"].as_table()->erase("provenance"); }),
            "tyre.characteristic.provenance: required key is missing");
  EXPECT_EQ(error_of([](toml::table& d) { d["tyre"]["characteristic"].as_table()->insert_or_assign("provenance", ""); }),
            "tyre.characteristic.provenance: expected a non-empty string saying where the table came from");
  EXPECT_EQ(error_of([](toml::table& d) { d["tyre"]["characteristic"].as_table()->insert_or_assign("min_slope_m", -0.1); }),
            "tyre.characteristic.min_slope_m: expected a number in [0, 1], got -0.1");
  EXPECT_EQ(error_of([](toml::table& d) { d["tyre"]["characteristic"].as_table()->erase("curve"); }),
            "tyre.characteristic.curve: required key is missing");
  EXPECT_EQ(error_of([](toml::table& d) { d["tyre"]["characteristic"].as_table()->insert_or_assign("curve", toml::array{}); }),
            "tyre.characteristic.curve: expected at least 1 table, got 0");
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 3).erase("fz_n"); }, &path),
            "tyre.characteristic.curve[3].fz_n: required key is missing");
  EXPECT_EQ(path, "tyre.characteristic.curve[3].fz_n");
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 3).insert_or_assign("mu", 0.0); }),
            "tyre.characteristic.curve[3].mu: expected a number > 0, got 0");
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 2).insert_or_assign("fy_sign", 2); }),
            "tyre.characteristic.curve[2].fy_sign: expected -1, 0 or 1, got 2");
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 2).insert_or_assign("fy_sign", 1.0); }),
            "tyre.characteristic.curve[2].fy_sign: expected an integer, got 1.0");
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 0).insert_or_assign("fz", 1.0); }),
            "tyre.characteristic.curve[0].fz: unknown key");
  // Too few points.
  EXPECT_EQ(error_of([](toml::table& d) {
              curve(d, 1).insert_or_assign("utilisation", toml::array{0.2, 0.5, 0.9});
              curve(d, 1).insert_or_assign("apparent_trail_m", toml::array{0.02, 0.015, 0.005});
            }),
            "tyre.characteristic.curve[1].utilisation: expected at least 4 numbers, got 3");
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 1).insert_or_assign("utilisation", toml::array{0.2, 0.5, 0.5, 0.9}); }),
            "tyre.characteristic.curve[1].utilisation: expected strictly increasing values, but element 2 (0.5) is "
            "not greater than element 1 (0.5)");
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 1)["apparent_trail_m"].as_array()->pop_back(); }),
            "tyre.characteristic.curve[1].apparent_trail_m: expected 41 numbers (as utilisation), got 40");
  // The force curve's slip angles (optional, but on every curve or none; the table checks the latter).
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 1)["slip_angle_rad"].as_array()->pop_back(); }),
            "tyre.characteristic.curve[1].slip_angle_rad: expected 41 numbers (as utilisation), got 40");
  EXPECT_EQ(error_of([](toml::table& d) { curve(d, 2).erase("slip_angle_rad"); }).rfind(
                "tyre.characteristic: curve 2 (Fz = ", 0),
            0u);
  EXPECT_NE(error_of([](toml::table& d) { curve(d, 2).erase("slip_angle_rad"); })
                .find("slip_angle missing, but curve 0 has one; expected slip angles on every curve or on none"),
            std::string::npos);
  // A brush characteristic takes no table keys.
  EXPECT_EQ(error_of([](toml::table& d) { d["tyre"]["characteristic"].as_table()->insert_or_assign("kind", "brush"); }),
            "tyre.characteristic.curve: unknown key");
}

TEST(CharacteristicConfig, TableErrorsNameTheTableAndTheProblem) {
  std::string path;
  // Loads 1900 ... 7000 N; the valid wheel loads 190 ... 650 kg start below the table.
  EXPECT_EQ(error_of([](toml::table& d) { d["sensors"]["wheel_load"].as_table()->insert_or_assign("valid_kg", toml::array{190.0, 650.0}); }, &path),
            "tyre.characteristic: loads 1900 ... 7000 N do not cover the required range 1863.26 ... 6374.32 N");
  EXPECT_EQ(path, "tyre.characteristic");
  // 720 kg = 7060.79 N is above the heaviest curve.
  EXPECT_EQ(error_of([](toml::table& d) { d["sensors"]["wheel_load"].as_table()->insert_or_assign("valid_kg", toml::array{200.0, 720.0}); }),
            "tyre.characteristic: loads 1900 ... 7000 N do not cover the required range 1961.33 ... 7060.79 N");
  // A curve whose trail rises with u everywhere has no monotonic branch.
  const std::string rising = error_of([](toml::table& d) {
    toml::array t;
    for (int k = 0; k < 41; ++k) t.push_back(0.01 + 0.0005 * k);
    curve(d, 0).insert_or_assign("apparent_trail_m", t);
  }, &path);
  EXPECT_EQ(rising.rfind("tyre.characteristic: curve 0 (Fz = 1900 N, mu = ", 0), 0u) << rising;
  EXPECT_NE(rising.find("apparent trail is flat or non-monotonic over the whole range of u"), std::string::npos) << rising;
  EXPECT_EQ(path, "tyre.characteristic");
  // Only one Fy sign: the table is split by sign, so both must be there.
  const std::string one_sided = error_of([](toml::table& d) {
    auto& curves = *d["tyre"]["characteristic"]["curve"].as_array();
    for (std::size_t i = curves.size(); i-- > 0;) {
      if (curves[i].as_table()->get("fy_sign")->value<int64_t>() == -1) curves.erase(curves.begin() + static_cast<long>(i));
    }
  });
  EXPECT_EQ(one_sided.rfind("tyre.characteristic: curves for fy_sign +1", 0), 0u) << one_sided;
}

TEST(CharacteristicConfig, BrushInversionThroughTheConfigIsBitIdenticalToTheClosedForm) {
  EstimatorConfig c = load_config(kDefault);
  c.estimator.model_error = ModelErrorConfig{};  // sigma from the sensor noise alone, as brush_invert's
  const WheelInversion inversion(c);
  const auto& sd = c.estimator.input_std;
  const tyre::InversionSigma sigma{sd.lateral_force, sd.aligning_moment, sd.wheel_load, sd.half_length};
  const tyre::InversionLimits limits{c.estimator.adhesion_min, c.estimator.adhesion_max, c.estimator.min_lateral_force};
  const double k = c.estimator.upper_bound_sigmas;
  ASSERT_EQ(k, 1.75);  // the bundled file's (docs/config.md)
  int compared = 0, observable = 0;
  for (double fz : {2500.0, 4000.0, 6000.0}) {
    for (double fy = -5000.0; fy <= 5000.0; fy += 370.0) {
      for (double trail = -0.005; trail <= 0.04; trail += 0.0021) {
        const double mz = -trail * fy, a = 0.04;
        const WheelInversionResult w = inversion.invert(fy, mz, fz, a);
        const tyre::BrushInversionResult b = tyre::brush_invert(fy, mz, fz, a, 0.0, sigma, limits);
        EXPECT_EQ(w.adhesion_fraction, b.adhesion_fraction);
        EXPECT_EQ(w.trail, b.trail);
        EXPECT_EQ(w.transition_point, b.transition_point);
        EXPECT_EQ(w.mu_potential_mz, b.mu_potential_mz);
        EXPECT_EQ(w.mu_potential_fy, b.mu_potential_fy);
        EXPECT_EQ(w.mu_used, b.mu_used);
        if (w.observable) {
          EXPECT_EQ(w.mu_potential, b.mu_potential_fy);
          // sigma: the linearised one, widened to the distance to the mu a trail k sigma longer
          // gives over k, or to a quarter of the value where that longer trail is already full
          // adhesion (k = upper_bound_sigmas, the bundled 1.75).
          const auto up = tyre::brush_invert(fy, mz + std::copysign(k * sigma.mz, mz), fz, a, 0.0, sigma, limits);
          const bool bounded = up.regime == tyre::InversionRegime::partial_sliding ||
                               up.regime == tyre::InversionRegime::full_sliding;
          const double upper = bounded ? (up.mu_potential_fy - b.mu_potential_fy) / k : 0.25 * b.mu_potential_fy;
          EXPECT_EQ(w.mu_potential_std, std::fmax(b.mu_potential_std, upper));
          EXPECT_GE(w.mu_potential_std, b.mu_potential_std);
          ++observable;
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(observable, compared / 10);
}

TEST(CharacteristicConfig, TableConfigIsTheInversionTheEstimatorUses) {
  EstimatorConfig c = load_config(kCalibrated);
  c.estimator.model_error = ModelErrorConfig{};  // sigma from the sensor noise alone, as the table's own invert
  const WheelInversion inversion(c);
  tyre::CharacteristicTableData data = c.tyre.characteristic_table;
  const auto table = tyre::TyreCharacteristic::table(data);
  const auto& sd = c.estimator.input_std;
  const tyre::InversionSigma sigma{sd.lateral_force, sd.aligning_moment, sd.wheel_load, sd.half_length};
  const tyre::InversionLimits limits{c.estimator.adhesion_min, c.estimator.adhesion_max, c.estimator.min_lateral_force};
  const double k = c.estimator.upper_bound_sigmas;
  int observable = 0, differs_from_brush = 0;
  for (double fz : {2500.0, 4000.0, 6000.0}) {
    for (double fy = -4000.0; fy <= 4000.0; fy += 410.0) {
      for (double trail = 0.0; trail <= 0.03; trail += 0.0013) {
        const double mz = -trail * fy, a = 0.04;
        const WheelInversionResult w = inversion.invert(fy, mz, fz, a);
        const tyre::InversionResult r = table.invert(fy, mz, fz, a, 0.0, sigma, limits);
        EXPECT_EQ(w.adhesion_fraction, r.adhesion_fraction);
        EXPECT_EQ(w.mu_potential_fy, r.mu_potential_fy);
        EXPECT_EQ(w.mu_used, r.mu_used);
        if (w.observable) {
          EXPECT_EQ(w.mu_potential, r.mu_potential_fy);
          const auto up = table.invert(fy, mz + std::copysign(k * sigma.mz, mz), fz, a, 0.0, sigma, limits);
          const bool bounded = up.regime == tyre::InversionRegime::partial_sliding ||
                               up.regime == tyre::InversionRegime::full_sliding;
          const double upper = bounded ? (up.mu_potential_fy - r.mu_potential_fy) / k : 0.25 * r.mu_potential_fy;
          EXPECT_EQ(w.mu_potential_std, std::fmax(r.mu_potential_std, upper));
          EXPECT_TRUE(std::isfinite(w.mu_potential) && w.mu_potential > 0.0);
          ++observable;
          const auto b = tyre::brush_invert(fy, mz, fz, a, 0.0, sigma, limits);
          if (std::fabs(b.mu_potential_fy - w.mu_potential) > 1e-3) ++differs_from_brush;
        }
      }
    }
  }
  EXPECT_GT(observable, 50);
  EXPECT_GT(differs_from_brush, observable / 2);  // it is not the brush under another name
}

// The trail residual (docs/method.md 6, "Trail residual") against its closed form for the brush:
// r = t - a rho(lambda), lambda = (1 - u)^(1/3), u = |Fy|/(mu Fz), over its first-order sigma, with
// the sample's own sigma of Fy and Mz (noise and model error, docs/method.md 6 "Uncertainty").
TEST(CharacteristicConfig, TrailResidualIsItsClosedFormWithTheSamplesSigmas) {
  EstimatorConfig c = load_config(kDefault);
  c.estimator.model_error = ModelErrorConfig{0.06, 0.05, 1.0, 2.9};  // every term non-zero
  const WheelInversion inversion(c);
  const auto& sd = c.estimator.input_std;
  const auto& me = c.estimator.model_error;
  int compared = 0;
  for (double fy : {1500.0, -2200.0}) {
    for (double trail : {0.008, 0.014, 0.02}) {
      const double fz = 4000.0, a = 0.06, mu = 0.8, mu_std = 0.05, mz = -trail * fy;
      const WheelInversionResult sample = inversion.invert(fy, mz, fz, a);
      const TrailResidual r = inversion.trail_residual(fy, mz, fz, a, mu, mu_std, sample);
      ASSERT_TRUE(r.valid);
      const double f = std::fabs(fy), u = f / (mu * fz), l = std::cbrt(1.0 - u), q = 1.0 + l + l * l;
      const double t_model = a * l * l * l / q, dt_du = -a * (3.0 + 2.0 * l + l * l) / (3.0 * q * q);
      const double s_fy = std::hypot(sd.lateral_force, me.lateral_force_relative * f);
      const double s_mz = std::hypot(sd.aligning_moment,
                                     std::hypot(me.trail_relative * std::fabs(mz), std::hypot(me.aligning_moment, me.reset_moment)));
      const double d_f = -(trail + dt_du * u) / f, d_mz = 1.0 / f, d_fz = dt_du * u / fz, d_mu = dt_du * u / mu;
      const double d_a = -t_model / a;
      const double sigma = std::sqrt(std::pow(d_mz * s_mz, 2) + std::pow(d_f * s_fy, 2) + std::pow(d_fz * sd.wheel_load, 2) +
                                     std::pow(d_a * sd.half_length, 2) + std::pow(d_mu * mu_std, 2));
      EXPECT_NEAR(r.normalised, (trail - t_model) / sigma, 1e-9 * std::max(1.0, std::fabs(r.normalised)));
      // As a measurement of mu (docs/method.md 6, "Lower bounds as measurements"): dr/dmu, also as
      // the residual's central difference in mu, and its sigma without the estimate's, and the
      // model-error part of that (the relative and absolute Mz terms, the relative Fy term).
      EXPECT_NEAR(r.sensitivity, d_mu, 1e-9 * std::fabs(d_mu));
      const double h = 1e-5;
      const double r_up = inversion.trail_residual(fy, mz, fz, a, mu + h, mu_std, sample).residual;
      const double r_down = inversion.trail_residual(fy, mz, fz, a, mu - h, mu_std, sample).residual;
      EXPECT_NEAR(r.sensitivity, (r_up - r_down) / (2.0 * h), 1e-6 * std::fabs(d_mu));
      EXPECT_LT(r.sensitivity, 0.0);
      EXPECT_NEAR(r.sample_std, std::sqrt(sigma * sigma - std::pow(d_mu * mu_std, 2)), 1e-12);
      const double model_mz = std::hypot(me.trail_relative * std::fabs(mz), std::hypot(me.aligning_moment, me.reset_moment));
      EXPECT_NEAR(r.model_std, std::hypot(d_mz * model_mz, d_f * me.lateral_force_relative * f), 1e-12);
      EXPECT_LT(r.model_std, r.sample_std);
      EXPECT_NEAR(sample.fy_std, s_fy, 1e-9);
      EXPECT_NEAR(sample.mz_std, s_mz, 1e-9);
      // The sample's sigmas are what it reads: without them the same residual is sharper.
      WheelInversionResult bare = sample;
      bare.fy_std = bare.mz_std = 0.0;
      const TrailResidual sharper = inversion.trail_residual(fy, mz, fz, a, mu, mu_std, bare);
      EXPECT_GT(std::fabs(sharper.normalised), 1.2 * std::fabs(r.normalised));
      ++compared;
    }
  }
  EXPECT_EQ(compared, 6);
}

// The estimate's upper end (docs/method.md 6): the mean trail t and t + k sigma_model(Mz)/|Fy|
// through the brush's closed form t/a = l^3 / (1 + l + l^2), mu = |Fy| / (Fz (1 - l^3)), with l
// found here by bisection (not the inversion's Newton). Unbounded where the longer trail is
// beyond a/3 or its l above adhesion_max; std = (mu(longer) - mu(t)) / k.
TEST(CharacteristicConfig, EstimateUpperEndIsTheBrushClosedFormAtTheModelSigma) {
  EstimatorConfig c = load_config(kDefault);
  c.estimator.model_error = ModelErrorConfig{0.06, 0.05, 1.0, 2.9};
  const WheelInversion inversion(c);
  const auto& me = c.estimator.model_error;
  const double k = c.estimator.model_upper_bound_sigmas, l_max = c.estimator.adhesion_max;
  ASSERT_EQ(k, 1.25);  // the bundled file's (docs/config.md)
  const auto ratio = [](double l) { return l * l * l / (1.0 + l + l * l); };
  const auto solve = [&](double rho) {
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 200; ++i) (ratio(0.5 * (lo + hi)) < rho ? lo : hi) = 0.5 * (lo + hi);
    return 0.5 * (lo + hi);
  };
  int bounded = 0, unbounded = 0;
  for (double fz : {2500.0, 4000.0, 6000.0}) {
    for (double fy : {-3000.0, -900.0, 700.0, 2600.0}) {
      for (double l = 0.1; l < 0.92; l += 0.04) {
        const double a = 0.05, trail = a * ratio(l), f = std::fabs(fy), mz = -trail * fy;
        const double model = std::hypot(me.trail_relative * std::fabs(mz), std::hypot(me.aligning_moment, me.reset_moment));
        const double rho_up = (trail + k * model / f) / a;
        const EstimateUpperEnd e = inversion.estimate_upper_end(fy, fz, a, trail);
        const double l_up = rho_up < 1.0 / 3.0 ? solve(rho_up) : 1.0;
        if (l_up > l_max) {
          EXPECT_FALSE(e.bounded) << fz << " " << fy << " " << l;
          ++unbounded;
          continue;
        }
        ASSERT_TRUE(e.bounded) << fz << " " << fy << " " << l;
        const double mu = f / (fz * (1.0 - l * l * l)), mu_up = f / (fz * (1.0 - l_up * l_up * l_up));
        EXPECT_NEAR(e.std, (mu_up - mu) / k, 1e-7) << fz << " " << fy << " " << l;
        EXPECT_GT(e.std, 0.0);
        ++bounded;
      }
    }
  }
  EXPECT_GT(bounded, 200);   // both sides of the verdict are exercised (228 and 24 of 252)
  EXPECT_GT(unbounded, 20);
  // Nothing to read (no trail, or a trail of the wrong sign): no verdict.
  for (double trail : {0.0, -0.01}) {
    const EstimateUpperEnd e = inversion.estimate_upper_end(1500.0, 4000.0, 0.05, trail);
    EXPECT_TRUE(e.bounded);
    EXPECT_EQ(e.std, 0.0);
  }
}
