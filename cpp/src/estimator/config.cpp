#include "tyrefric/estimator/config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>


#include "config/table_reader.hpp"
#include "estimator/config_reader.hpp"
#include "estimator/monitors/config_reader.hpp"
#include "tyrefric/geometry/tie_rod.hpp"
#include "tyrefric/vehicle/steering.hpp"
#include "tyrefric/vehicle/wheel_load.hpp"

namespace tyrefric::estimator {
namespace {

using config::TableReader;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::vector<double> scaled(std::vector<double> v, double factor) {
  for (double& x : v) x *= factor;
  return v;
}

// Re-throws a class constructor's std::invalid_argument as a ConfigError on the table's path,
// so every configuration error has the same shape.
// The class messages already start with the key path, so the ConfigError's what() is theirs.
template <typename F>
auto validated(const std::string& key_path, F&& build) {
  try {
    return build();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw ConfigError(key_path, std::string("invalid: ") + e.what());
  }
}

vehicle::VehicleParameters read_vehicle(TableReader r) {
  vehicle::VehicleParameters p;
  p.mass = r.positive("mass_kg");
  p.yaw_inertia = r.positive("yaw_inertia_kgm2");
  p.cg_to_front_axle = r.positive("cg_to_front_axle_m");
  p.cg_to_rear_axle = r.positive("cg_to_rear_axle_m");
  p.cg_height = r.positive("cg_height_m");
  p.track_width = r.positive("track_width_m");
  p.front_roll_stiffness_share = r.number_in("front_roll_stiffness_share", 0.0, 1.0);
  r.finish();
  return p;
}

SteeringConfig read_steering(TableReader r) {
  SteeringConfig s;
  const bool table = r.has("steering_wheel_angle_deg") || r.has("wheel_angle_deg");
  if (table && r.has("ratio")) r.fail("ratio", "give either ratio or the table (steering_wheel_angle_deg, wheel_angle_deg), not both");
  if (table) {
    s.steering_wheel_angles = scaled(r.strictly_increasing("steering_wheel_angle_deg"), kDegToRad);
    s.wheel_angles = scaled(r.strictly_increasing("wheel_angle_deg"), kDegToRad);
    if (s.wheel_angles.size() != s.steering_wheel_angles.size()) {
      r.fail("wheel_angle_deg", "expected " + std::to_string(s.steering_wheel_angles.size()) +
                                    " numbers (as steering_wheel_angle_deg), got " + std::to_string(s.wheel_angles.size()));
    }
  } else {
    s.ratio = r.positive("ratio");
  }
  // Alignment spec and K&C compliance steer (docs/method.md 2): a few minutes of arc, a few tenths
  // of a degree per kN; the bounds only catch a unit slip (degrees for radians).
  s.alignment.toe_in = r.number_in_or("toe_in_rad", -0.02, 0.02, 0.0);
  s.alignment.compliance_steer = r.number_in_or("compliance_steer_rad_per_n", 0.0, 1e-4, 0.0);
  r.finish();
  return s;
}

geometry::SuspensionHardPoints read_hard_points(TableReader r) {
  geometry::SuspensionHardPoints p;
  p.lower_ball_joint = r.vec3("lower_ball_joint_m");
  p.upper_strut_mount = r.vec3("upper_strut_mount_m");
  p.control_arm_front_bush = r.vec3("control_arm_front_bush_m");
  p.control_arm_rear_bush = r.vec3("control_arm_rear_bush_m");
  p.contact_patch_centre = r.vec3("contact_patch_centre_m");
  p.wheel_centre = r.vec3("wheel_centre_m");
  p.steering_arm_ball_joint = r.vec3("steering_arm_ball_joint_m");
  p.rack_inner_joint = r.vec3("rack_inner_joint_m");
  r.finish();
  return p;
}

tyre::LoadCurve read_load_curve(TableReader r, const char* value_key, bool with_model) {
  tyre::LoadCurve c;
  const std::string model = with_model ? r.choice("model", {"table", "power_law"}) : "table";
  if (model == "table") {
    c.model = tyre::LoadCurve::Model::table;
    c.fz = r.strictly_increasing("fz_n");
    c.values = r.numbers(value_key, 2);
    if (c.values.size() != c.fz.size()) {
      r.fail(value_key, "expected " + std::to_string(c.fz.size()) + " numbers (as fz_n), got " +
                            std::to_string(c.values.size()));
    }
    for (std::size_t i = 0; i < c.values.size(); ++i) {
      if (!(c.values[i] > 0.0)) r.fail(value_key, "element " + std::to_string(i) + ": expected a number > 0");
    }
    if (!(c.fz.front() > 0.0)) r.fail("fz_n", "expected loads > 0 N");
    // The power-law keys may stay in the file as documentation of a fit; validated if present.
    if (with_model) {
      if (r.has("power_law_k")) r.positive("power_law_k");
      if (r.has("power_law_n")) r.number("power_law_n");
    }
  } else {
    c.model = tyre::LoadCurve::Model::power_law;
    c.power_law_k = r.positive("power_law_k");
    c.power_law_n = r.number_in("power_law_n", -2.0, 2.0);
    if (r.has("fz_n")) r.strictly_increasing("fz_n");
    if (r.has(value_key)) r.numbers(value_key, 2);
  }
  r.finish();
  return c;
}

// [tyre.characteristic]: the keys are checked here; what needs the whole table (monotonic
// branch, signs, duplicate loads, coverage of the wheel-load range) is checked by
// tyre::TyreCharacteristic::table() once the wheel-load range is known (config_from_document).
CharacteristicKind read_characteristic(TableReader c, TyreConfig& t) {
  const std::string kind = c.choice("kind", {"brush", "table"});
  if (kind == "brush") {
    c.finish();
    return CharacteristicKind::brush;
  }
  tyre::CharacteristicTableData& data = t.characteristic_table;
  data.name = c.prefix();
  t.characteristic_provenance = c.string("provenance");
  if (t.characteristic_provenance.empty()) c.fail("provenance", "expected a non-empty string saying where the table came from");
  data.min_slope = c.has("min_slope_m") ? c.number_in("min_slope_m", 0.0, 1.0) : data.min_slope;
  for (TableReader curve : c.tables("curve")) {
    tyre::CharacteristicCurve k;
    k.load = curve.positive("fz_n");
    k.mu = curve.positive("mu");
    const auto sign = curve.integer("fy_sign");
    if (sign < -1 || sign > 1) curve.fail("fy_sign", "expected -1, 0 or 1, got " + std::to_string(sign));
    k.fy_sign = static_cast<int>(sign);
    k.utilisation = curve.strictly_increasing("utilisation", 4);
    k.apparent_trail = curve.numbers("apparent_trail_m", 4);
    if (k.apparent_trail.size() != k.utilisation.size()) {
      curve.fail("apparent_trail_m", "expected " + std::to_string(k.utilisation.size()) +
                                         " numbers (as utilisation), got " + std::to_string(k.apparent_trail.size()));
    }
    if (curve.has("slip_angle_rad")) {  // optional: the force curve Fy(alpha) (docs/characteristic.md)
      k.slip_angle = curve.strictly_increasing("slip_angle_rad", 4);
      if (k.slip_angle.size() != k.utilisation.size()) {
        curve.fail("slip_angle_rad", "expected " + std::to_string(k.utilisation.size()) +
                                         " numbers (as utilisation), got " + std::to_string(k.slip_angle.size()));
      }
    }
    curve.finish();
    data.curves.push_back(std::move(k));
  }
  c.finish();
  return CharacteristicKind::table;
}

TyreConfig read_tyre(TableReader r) {
  TyreConfig t;
  t.name = r.string_or("name", "");
  t.dynamic_rolling_radius = r.positive("dynamic_rolling_radius_m");
  const std::string source = r.choice("half_length_source", {"footprint", "effective_trail"});
  t.half_length_source =
      source == "footprint" ? tyre::HalfLengthSource::footprint : tyre::HalfLengthSource::effective_trail;
  t.footprint = read_load_curve(r.table("footprint"), "half_length_m", true);
  if (auto z = r.table_if("zero_slip_trail")) {
    t.zero_slip_trail = read_load_curve(*z, "trail_m", true);
  } else if (t.half_length_source == tyre::HalfLengthSource::effective_trail) {
    r.fail("zero_slip_trail", "required table is missing (half_length_source = \"effective_trail\" needs t0(Fz))");
  }
  if (auto c = r.table_if("cornering_stiffness")) t.cornering_stiffness = read_load_curve(*c, "stiffness_n_per_rad", false);
  t.characteristic = read_characteristic(r.table("characteristic"), t);
  r.finish();
  return t;
}

void read_sensors(TableReader r, EstimatorConfig& cfg) {
  {
    TableReader o = r.table("optical_velocity");
    cfg.optical_sensor_position = o.vec2("position_from_cg_m");
    o.finish();
  }
  {
    TableReader t = r.table("tie_rod");
    cfg.tie_rod.load_washer_sensitivity_pc_per_n = t.positive("load_washer_sensitivity_pc_per_n");
    cfg.tie_rod.amplifier_scale_pc_per_v = t.positive("amplifier_scale_pc_per_v");
    cfg.tie_rod.amplifier_output_range_v = t.positive("amplifier_output_range_v");
    const auto bits = t.integer("adc_bits");
    if (bits < 2 || bits > 32) t.fail("adc_bits", "expected an integer in [2, 32], got " + std::to_string(bits));
    cfg.tie_rod.adc_bits = static_cast<int>(bits);
    t.finish();
  }
  {
    TableReader a = r.table("arm_angle");
    const double s = a.number("differential_sensitivity_v_per_deg");
    if (!(s != 0.0)) a.fail("differential_sensitivity_v_per_deg", "expected a non-zero number, got 0");
    cfg.arm_angle.differential_sensitivity_v_per_deg = s;
    cfg.arm_angle.zero_offset_v = a.number("zero_offset_v");
    const Eigen::Vector2d range = a.vec2("range_deg");
    if (!(range[0] < range[1])) a.fail("range_deg", "expected [min, max] with min < max");
    cfg.arm_angle.range_min = range[0] * kDegToRad;
    cfg.arm_angle.range_max = range[1] * kDegToRad;
    a.finish();
  }
  {
    TableReader w = r.table("wheel_load");
    const std::string source = w.choice("source", {"arm_angle_table", "load_transfer_model"});
    cfg.wheel_load.source =
        source == "arm_angle_table" ? WheelLoadSource::arm_angle_table : WheelLoadSource::load_transfer_model;
    const bool need_table = cfg.wheel_load.source == WheelLoadSource::arm_angle_table;
    if (need_table || w.has("arm_angle_deg") || w.has("wheel_load_kg")) {
      cfg.wheel_load.arm_angles = scaled(w.strictly_increasing("arm_angle_deg"), kDegToRad);
      cfg.wheel_load.loads = scaled(w.strictly_increasing("wheel_load_kg"), vehicle::kStandardGravity);
      if (cfg.wheel_load.loads.size() != cfg.wheel_load.arm_angles.size()) {
        w.fail("wheel_load_kg", "expected " + std::to_string(cfg.wheel_load.arm_angles.size()) +
                                    " numbers (as arm_angle_deg), got " + std::to_string(cfg.wheel_load.loads.size()));
      }
    }
    const Eigen::Vector2d valid = w.vec2("valid_kg");
    if (!(valid[0] >= 0.0 && valid[0] < valid[1])) w.fail("valid_kg", "expected [min, max] with 0 <= min < max");
    cfg.wheel_load.valid_min = valid[0] * vehicle::kStandardGravity;
    cfg.wheel_load.valid_max = valid[1] * vehicle::kStandardGravity;
    w.finish();
  }
  r.finish();
}

std::optional<geometry::LeverArmTable> read_lever_arm(std::optional<TableReader> r) {
  if (!r) return std::nullopt;
  auto steer = scaled(r->strictly_increasing("steering_angle_deg"), kDegToRad);
  auto arm = scaled(r->strictly_increasing("arm_angle_deg"), kDegToRad);
  auto lever = r->matrix("lever_arm_m", steer.size(), arm.size());
  r->finish();
  return validated(r->prefix(), [&] { return geometry::LeverArmTable(steer, arm, lever); });
}

TuningConfig read_tuning(TableReader r) {
  TuningConfig t;
  t.min_speed = r.positive("min_speed_m_s");
  t.adhesion_min = r.number_in("adhesion_min", 0.0, 1.0);
  t.adhesion_max = r.number_in("adhesion_max", 0.0, 1.0);
  if (!(t.adhesion_min < t.adhesion_max)) {
    r.fail("adhesion_max", "expected a number greater than adhesion_min (" + std::to_string(t.adhesion_min) + ")");
  }
  t.min_mu_used = r.number_in("min_mu_used", 0.0, 10.0);
  t.min_lateral_force = r.positive("min_lateral_force_n");
  t.yaw_acceleration_cutoff_hz = r.positive("yaw_acceleration_cutoff_hz");
  t.signal_timeout_s = r.positive("signal_timeout_s");
  // "none" | "absolute" | "relative_to_reset"; the booleans of schema 1 files mean none / absolute.
  if (r.holds_boolean("vertical_load_moment")) {
    t.vertical_load_moment.mode = r.boolean_or("vertical_load_moment", false) ? geometry::VerticalLoadMoment::absolute
                                                                              : geometry::VerticalLoadMoment::none;
  } else {
    const std::string mode = r.choice_or("vertical_load_moment", {"none", "absolute", "relative_to_reset"}, "none");
    t.vertical_load_moment.mode = mode == "absolute"            ? geometry::VerticalLoadMoment::absolute
                                  : mode == "relative_to_reset" ? geometry::VerticalLoadMoment::relative_to_reset
                                                                : geometry::VerticalLoadMoment::none;
  }
  // Load at the piezo chain's reset (driving straight); < 0: the static front wheel load.
  t.vertical_load_moment.reset_load = r.number_in_or("vertical_load_reset_load_n", 0.0, 1e5, -1.0);
  // The tyre's own straight-ahead forces at that reset (left tyre; written by calibrate characteristic).
  t.vertical_load_moment.reset_lateral_force = r.number_in_or("vertical_load_reset_lateral_force_n", -5000.0, 5000.0, 0.0);
  t.vertical_load_moment.reset_aligning_moment =
      r.number_in_or("vertical_load_reset_aligning_moment_nm", -200.0, 200.0, 0.0);
  // Its spread over the friction level of the reset's surface, which is not known (docs/method.md 3).
  const double reset_moment_std = r.number_in_or("vertical_load_reset_moment_std_nm", 0.0, 100.0, 0.0);
  t.model_error.reset_moment =
      t.vertical_load_moment.mode == geometry::VerticalLoadMoment::relative_to_reset ? reset_moment_std : 0.0;
  t.lateral_force_split = r.choice_or("lateral_force_split", {"load", "slip_angle"}, "load") == "slip_angle"
                              ? LateralForceSplitMode::slip_angle
                              : LateralForceSplitMode::load;
  t.mu_max = r.number_in_or("mu_max", 0.1, 10.0, 1.6);
  t.lower_bound_sigmas = r.number_in_or("lower_bound_sigmas", 0.0, 10.0, 5.0);
  t.upper_bound_sigmas = r.number_in_or("upper_bound_sigmas", 0.1, 10.0, 1.75);
  t.model_upper_bound_sigmas = r.number_in_or("model_upper_bound_sigmas", 0.0, 10.0, 1.25);
  if (auto m = r.table_if("model_error")) {
    t.model_error.lateral_force_relative = m->number_in_or("lateral_force_relative", 0.0, 1.0, 0.0);
    t.model_error.trail_relative = m->number_in_or("trail_relative", 0.0, 1.0, 0.0);
    t.model_error.aligning_moment = m->number_in_or("aligning_moment_nm", 0.0, 100.0, 0.0);
    m->finish();
  }
  {
    TableReader s = r.table("input_std");
    t.input_std.lateral_force = s.positive("lateral_force_n");
    t.input_std.aligning_moment = s.positive("aligning_moment_nm");
    t.input_std.wheel_load = s.positive("wheel_load_n");
    t.input_std.half_length = s.positive("half_length_m");
    s.finish();
  }
  {
    TableReader f = r.table("fusion");
    t.fusion.initial_mu = f.number_in("initial_mu", 0.01, 3.0);
    t.fusion.initial_std = f.positive("initial_std");
    t.fusion.process_noise_per_sqrt_s = f.positive("process_noise_per_sqrt_s");
    t.fusion.outlier_gate_sigma = f.number_in("outlier_gate_sigma", 1.0, 100.0);
    t.fusion.follow_time_s = f.positive("follow_time_s");
    t.fusion.min_std = f.number_in("min_std", 0.0, 1.0);
    t.fusion.change_drift_sigma = f.number_in_or("change_drift_sigma", 0.0, 10.0, 0.5);
    t.fusion.change_threshold_sigma = f.number_in_or("change_threshold_sigma", 0.0, 100.0, 0.0);
    t.fusion.trail_contradiction_sigma = f.number_in_or("trail_contradiction_sigma", 0.0, 100.0, 0.0);
    t.fusion.min_updates = static_cast<int>(f.integer_in_or("min_updates", 0, 1000000, 0));
    t.fusion.linearise_lower_bounds = f.boolean_or("linearise_lower_bounds", false);
    t.fusion.moment_jump_sigmas = f.number_in_or("moment_jump_sigmas", 0.0, 100.0, 0.0);
    f.finish();
  }
  if (auto l = r.table_if("trail_learner")) {
    TrailLearnerConfig& c = t.trail_learner;
    c.enabled = l->boolean_or("enabled", false);
    if (!l->has("enabled")) l->fail("enabled", "required key is missing");
    c.fz_bin_edges = l->strictly_increasing("fz_bin_edges_n", 2);
    if (!(c.fz_bin_edges.front() >= 0.0)) l->fail("fz_bin_edges_n", "expected loads >= 0 N");
    if (c.fz_bin_edges.size() > 33) {
      l->fail("fz_bin_edges_n", "expected at most 33 edges (32 bins), got " + std::to_string(c.fz_bin_edges.size()));
    }
    c.min_lateral_force = l->positive("min_lateral_force_n");
    c.max_mu_used = l->number_in("max_mu_used", 0.0, 1.0);
    c.max_slip_angle = l->positive("max_slip_angle_deg") * kDegToRad;
    c.min_samples = l->positive("min_samples");
    c.forgetting_time_s = l->positive("forgetting_time_s");
    const Eigen::Vector2d bounds = l->vec2("trail_bounds_m");
    if (!(bounds[0] > 0.0 && bounds[0] < bounds[1])) l->fail("trail_bounds_m", "expected [min, max] with 0 < min < max");
    c.trail_min = bounds[0];
    c.trail_max = bounds[1];
    l->finish();
  }
  t.monitors = monitors::detail::read_monitors_config(r.table_if("monitors"));
  r.finish();
  return t;
}

}  // namespace

namespace detail {

toml::table read_config_document(const std::string& path) { return config::parse_file(path); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  return text.str();
}

EstimatorConfig config_from_document(const toml::table& root, std::string source) {
  EstimatorConfig cfg;
  cfg.source = std::move(source);
  TableReader r(root, "");
  const auto version = r.integer("schema_version");
  if (version != 1) r.fail("schema_version", "expected 1, got " + std::to_string(version));
  cfg.schema_version = 1;
  cfg.vehicle = read_vehicle(r.table("vehicle"));
  cfg.steering = read_steering(r.table("steering"));
  {
    TableReader s = r.table("suspension");
    cfg.suspension_left = read_hard_points(s.table("left"));
    if (auto right = s.table_if("right")) {
      cfg.suspension_right = read_hard_points(*right);
      cfg.suspension_right_given = true;
    } else {
      cfg.suspension_right = geometry::mirrored(cfg.suspension_left);
    }
    s.finish();
    // The geometry classes check what a table of numbers cannot (degenerate axes, no lever arm).
    validated(s.prefix(), [&] {
      geometry::TieRodGeometry left(geometry::SteeringAxisGeometry(cfg.suspension_left, geometry::Side::left));
      geometry::TieRodGeometry right(geometry::SteeringAxisGeometry(cfg.suspension_right, geometry::Side::right));
      return 0;
    });
  }
  cfg.lever_arm = read_lever_arm(r.table_if("tie_rod_lever_arm"));
  cfg.tyre = read_tyre(r.table("tyre"));
  read_sensors(r.table("sensors"), cfg);
  cfg.estimator = read_tuning(r.table("estimator"));
  {
    // The piezo chain's reset state: straight ahead at the static front wheel load unless configured.
    geometry::VerticalLoadMomentModel& vl = cfg.estimator.vertical_load_moment;
    if (vl.reset_load < 0.0) {
      const vehicle::VehicleParameters& v = cfg.vehicle;
      vl.reset_load = v.mass * vehicle::kStandardGravity * v.cg_to_rear_axle / (2.0 * v.wheelbase());
    }
    if (cfg.wheel_load.source == WheelLoadSource::arm_angle_table) {
      vl.reset_arm_angle = vehicle::WheelLoadTable(cfg.wheel_load.arm_angles, cfg.wheel_load.loads,
                                                   cfg.wheel_load.valid_min, cfg.wheel_load.valid_max)
                               .arm_angle(vl.reset_load);
    }
  }
  if (r.has("can")) r.skip("can");  // the pipeline's section (pipeline/config.hpp)
  r.finish();
  if (cfg.estimator.lateral_force_split == LateralForceSplitMode::slip_angle && !cfg.tyre.cornering_stiffness) {
    throw ConfigError("tyre.cornering_stiffness",
                      "required table is missing (estimator.lateral_force_split = \"slip_angle\" needs C(Fz); "
                      "`tyrefric calibrate characteristic` writes it, or set lateral_force_split = \"load\")");
  }
  if (cfg.tyre.characteristic == CharacteristicKind::table) {
    // The table must cover every load the estimator accepts (beyond it the inversion would
    // silently extrapolate): the wheel-load sensor's valid range.
    cfg.tyre.characteristic_table.required_load_min = cfg.wheel_load.valid_min;
    cfg.tyre.characteristic_table.required_load_max = cfg.wheel_load.valid_max;
    const std::string& name = cfg.tyre.characteristic_table.name;
    try {
      make_characteristic(cfg.tyre);
    } catch (const std::invalid_argument& e) {
      // The class names the table itself ("tyre.characteristic: ..."); keep its words once.
      std::string message = e.what();
      if (message.rfind(name + ": ", 0) == 0) message.erase(0, name.size() + 2);
      throw ConfigError(name, message);
    }
  }
  if (cfg.wheel_load.source == WheelLoadSource::arm_angle_table) {
    validated("sensors.wheel_load", [&] {
      return vehicle::WheelLoadTable(cfg.wheel_load.arm_angles, cfg.wheel_load.loads, cfg.wheel_load.valid_min,
                                     cfg.wheel_load.valid_max);
    });
  }
  return cfg;
}

}  // namespace detail

tyre::TyreCharacteristic make_characteristic(const TyreConfig& tyre) {
  return tyre.characteristic == CharacteristicKind::table ? tyre::TyreCharacteristic::table(tyre.characteristic_table)
                                                          : tyre::TyreCharacteristic::brush();
}

EstimatorConfig load_config(const std::string& path) {
  EstimatorConfig cfg = detail::config_from_document(detail::read_config_document(path), path);
  cfg.document = detail::read_text(path);
  return cfg;
}

EstimatorConfig load_config_string(std::string_view text, std::string_view source_name) {
  EstimatorConfig cfg = detail::config_from_document(config::parse_string(text, source_name), std::string(source_name));
  cfg.document = std::string(text);
  return cfg;
}

std::string installed_default_config_path() {
#ifdef TYREFRIC_INSTALL_DATADIR
  return std::string(TYREFRIC_INSTALL_DATADIR) + "/golf_mk5_variant.toml";
#else
  return "golf_mk5_variant.toml";
#endif
}

}  // namespace tyrefric::estimator
