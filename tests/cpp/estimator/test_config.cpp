// The configuration loader: the bundled reference car loads with the values written in it,
// every required key missing in turn gives an error naming that key, unknown keys and wrong
// shapes are named, and [can] is left to the CAN area.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "estimator/config_reader.hpp"
#include "pipeline/config_reader.hpp"
#include "tyrefric/estimator/config.hpp"

using namespace tyrefric;
using namespace tyrefric::estimator;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
const std::string kDefault = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml";
const std::string kDbcDir = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc";

// Keys of the bundled file that may be left out (documented as optional in docs/config.md).
const std::set<std::string> kOptionalKeys = {
    "tyre.name", "estimator.vertical_load_moment", "estimator.lateral_force_split", "estimator.mu_max",
    "estimator.lower_bound_sigmas", "estimator.upper_bound_sigmas", "estimator.model_upper_bound_sigmas",
    "estimator.model_error.lateral_force_relative",
    "estimator.model_error.trail_relative", "estimator.model_error.aligning_moment_nm",
    "estimator.fusion.change_drift_sigma", "estimator.fusion.change_threshold_sigma", "estimator.fusion.min_updates",
    "estimator.fusion.trail_contradiction_sigma", "estimator.fusion.linearise_lower_bounds", "estimator.fusion.moment_jump_sigmas", "steering.toe_in_rad", "steering.compliance_steer_rad_per_n"};

void collect_leaves(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [key, node] : t) {
    const std::string path = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const auto* sub = node.as_table()) collect_leaves(*sub, path, out);
    else out.push_back(path);
  }
}

void erase_path(toml::table& root, const std::string& path) {
  toml::table* t = &root;
  std::size_t start = 0;
  for (std::size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1) {
    t = (*t)[path.substr(start, dot - start)].as_table();
  }
  t->erase(path.substr(start));
}

ConfigError error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError";
  return ConfigError("", "none");
}
}  // namespace

TEST(Config, DefaultLoadsWithTheValuesOfTheFile) {
  const EstimatorConfig c = load_config(kDefault);
  EXPECT_EQ(c.source, kDefault);
  EXPECT_DOUBLE_EQ(c.vehicle.mass, 1590.0);
  EXPECT_DOUBLE_EQ(c.vehicle.wheelbase(), 1.09 + 1.48);
  EXPECT_DOUBLE_EQ(c.steering.ratio, 14.96);
  EXPECT_DOUBLE_EQ(c.suspension_left.lower_ball_joint.y(), 0.745);
  EXPECT_FALSE(c.suspension_right_given);
  EXPECT_DOUBLE_EQ(c.suspension_right.lower_ball_joint.y(), -0.745);
  EXPECT_FALSE(c.lever_arm.has_value());
  EXPECT_EQ(c.tyre.half_length_source, tyre::HalfLengthSource::footprint);
  EXPECT_DOUBLE_EQ(c.tyre.footprint.values.front(), 0.03772);
  EXPECT_NEAR(c.tie_rod.newton_per_volt(), 1000.0, 1e-9);  // 2300 pC/V / 2.3 pC/N
  EXPECT_NEAR(c.tie_rod.force_range(), 10000.0, 1e-6);
  EXPECT_NEAR(c.arm_angle.range_max, 45 * kDeg, 1e-15);
  EXPECT_EQ(c.wheel_load.source, WheelLoadSource::arm_angle_table);
  EXPECT_NEAR(c.wheel_load.loads[2], 450.0 * 9.80665, 1e-9);
  EXPECT_NEAR(c.wheel_load.arm_angles[0], -16 * kDeg, 1e-15);
  EXPECT_NEAR(c.wheel_load.valid_min, 200 * 9.80665, 1e-9);
  EXPECT_DOUBLE_EQ(c.estimator.fusion.follow_time_s, 0.5);
  EXPECT_FALSE(c.estimator.trail_learner.enabled);
  EXPECT_NEAR(c.estimator.trail_learner.max_slip_angle, 2 * kDeg, 1e-15);
}

TEST(Config, EveryRequiredKeyMissingInTurnIsNamed) {
  const toml::table original = detail::read_config_document(kDefault);
  std::vector<std::string> leaves;
  collect_leaves(original, "", leaves);
  ASSERT_GT(leaves.size(), 60u);
  for (const std::string& key : leaves) {
    if (key.rfind("can.", 0) == 0) continue;  // the [can] schema's key-path tests are in tests/cpp/can
    toml::table doc = original;
    erase_path(doc, key);
    // Every key of [estimator.monitors] is optional (built-in defaults, docs/monitors.md).
    if (kOptionalKeys.count(key) || key.rfind("estimator.monitors.", 0) == 0) {
      EXPECT_NO_THROW(pipeline::detail::config_from_document(doc, "test", kDbcDir)) << key;
      continue;
    }
    const ConfigError e = error_of([&] { pipeline::detail::config_from_document(doc, "test", kDbcDir); });
    EXPECT_EQ(e.key_path(), key);
    EXPECT_EQ(std::string(e.what()), key + ": required key is missing");
  }
}

TEST(Config, WrongShapeNamesPathValueAndExpectation) {
  toml::table doc = detail::read_config_document(kDefault);
  auto& arr = *doc["suspension"]["left"]["lower_ball_joint_m"].as_array();
  arr.erase(arr.begin() + 2);
  const ConfigError e = error_of([&] { pipeline::detail::config_from_document(doc, "test", kDbcDir); });
  EXPECT_STREQ(e.what(), "suspension.left.lower_ball_joint_m: expected 3 numbers, got 2");
}

TEST(Config, UnknownKeysAreErrorsAlsoInTheCanSection) {
  toml::table doc = detail::read_config_document(kDefault);
  doc["estimator"].as_table()->insert("min_sped_m_s", 5.0);
  EXPECT_STREQ(error_of([&] { pipeline::detail::config_from_document(doc, "t", kDbcDir); }).what(), "estimator.min_sped_m_s: unknown key");

  // [can] goes to the CAN area's parser in the same load: same key paths, same strictness.
  const std::string dbc_dir = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc";
  toml::table with_can = detail::read_config_document(kDefault);
  const pipeline::PipelineConfig cfg = pipeline::detail::config_from_document(with_can, "t", dbc_dir);
  ASSERT_TRUE(cfg.can.has_value());
  EXPECT_EQ(cfg.can->buses.size(), 3u);
  EXPECT_DOUBLE_EQ(cfg.can->estimator_rate_hz, 200.0);
  with_can["can"].as_table()->insert("anything", 1);
  EXPECT_STREQ(error_of([&] { pipeline::detail::config_from_document(with_can, "t", dbc_dir); }).what(), "can.anything: unknown key");
}

TEST(Config, ValueErrorsNameTheExpectation) {
  const auto with = [](const std::function<void(toml::table&)>& edit) {
    toml::table doc = detail::read_config_document(kDefault);
    edit(doc);
    return std::string(error_of([&] { pipeline::detail::config_from_document(doc, "t", kDbcDir); }).what());
  };
  EXPECT_EQ(with([](toml::table& d) { d["vehicle"].as_table()->insert_or_assign("mass_kg", -3.0); }),
            "vehicle.mass_kg: expected a number > 0, got -3");
  EXPECT_EQ(with([](toml::table& d) { d["tyre"]["characteristic"].as_table()->insert_or_assign("kind", "tabel"); }),
            "tyre.characteristic.kind: expected one of \"brush\", \"table\", got \"tabel\"");
  EXPECT_EQ(with([](toml::table& d) { d["tyre"]["characteristic"].as_table()->insert_or_assign("kind", "table"); }),
            "tyre.characteristic.provenance: required key is missing");
  EXPECT_EQ(with([](toml::table& d) { d["tyre"].as_table()->insert_or_assign("half_length_source", "effective_trail"); }),
            "tyre.zero_slip_trail: required table is missing (half_length_source = \"effective_trail\" needs t0(Fz))");
  EXPECT_EQ(with([](toml::table& d) { d["estimator"].as_table()->insert_or_assign("adhesion_max", 0.01); }),
            "estimator.adhesion_max: expected a number greater than adhesion_min (0.050000)");
  EXPECT_EQ(with([](toml::table& d) { d.insert_or_assign("schema_version", 2); }), "schema_version: expected 1, got 2");
  EXPECT_EQ(with([](toml::table& d) { d["steering"].as_table()->insert("wheel_angle_deg", toml::array{1.0, 2.0}); }),
            "steering.ratio: give either ratio or the table (steering_wheel_angle_deg, wheel_angle_deg), not both");
  // Toe in degrees where radians belong: caught, not a 5-degree toe.
  EXPECT_EQ(with([](toml::table& d) { d["steering"].as_table()->insert_or_assign("toe_in_rad", 0.083); }),
            "steering.toe_in_rad: expected a number in [-0.02, 0.02], got 0.083");
}

TEST(Config, LeverArmTableAndEffectiveTrailAreRead) {
  const std::string extra = R"(
[tie_rod_lever_arm]
steering_angle_deg = [-20.0, 20.0]
arm_angle_deg = [-10.0, 0.0, 10.0]
lever_arm_m = [[0.13, 0.135, 0.14], [0.12, 0.125, 0.13]]
)";
  std::string text;
  {
    std::ifstream in(kDefault);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Switch the half-length source by editing the text (as a user would).
  const std::string from = "half_length_source = \"footprint\"";
  text.replace(text.find(from), from.size(), "half_length_source = \"effective_trail\"");
  text += extra + "\n[tyre.zero_slip_trail]\nmodel = \"power_law\"\npower_law_k = 0.0005\npower_law_n = 0.5\n";
  // [tyre.zero_slip_trail] after [tie_rod_lever_arm] is still the tyre's sub-table in TOML.
  const EstimatorConfig c = pipeline::load_config_string(text, "edited", kDbcDir);
  ASSERT_TRUE(c.lever_arm.has_value());
  EXPECT_NEAR(c.lever_arm->lookup(0.0, 0.0, geometry::Side::left).lever_arm, 0.13, 1e-12);
  ASSERT_TRUE(c.tyre.zero_slip_trail.has_value());
  const tyre::ContactLength length(c.tyre.half_length_source, *c.tyre.zero_slip_trail);
  EXPECT_NEAR(length.half_length(4000.0).value, 3.0 * 0.0005 * std::sqrt(4000.0), 1e-12);
}

TEST(Config, ResetMomentSigmaCountsOnlyForAPiezoChain) {
  // docs/method.md 3: the reset state's spread is part of the Mz model error only where the chain
  // is zeroed at a reset (relative_to_reset); a strain-gauge chain has no reset state.
  std::string text;
  {
    std::ifstream in(kDefault);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string mode = "vertical_load_moment = \"relative_to_reset\"";
  ASSERT_NE(text.find(mode), std::string::npos);
  text.replace(text.find(mode), mode.size(), mode + "\nvertical_load_reset_moment_std_nm = 3.5");
  const EstimatorConfig piezo = pipeline::load_config_string(text, "piezo", kDbcDir);
  EXPECT_EQ(piezo.estimator.model_error.reset_moment, 3.5);
  EXPECT_EQ(piezo.estimator.model_error.aligning_moment, 1.0);  // the bundled file's value
  text.replace(text.find(mode), mode.size(), "vertical_load_moment = \"absolute\"");
  const EstimatorConfig gauge = pipeline::load_config_string(text, "strain gauge", kDbcDir);
  EXPECT_EQ(gauge.estimator.model_error.reset_moment, 0.0);
}
