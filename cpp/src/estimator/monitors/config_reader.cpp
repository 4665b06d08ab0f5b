#include "estimator/monitors/config_reader.hpp"

#include <string>

namespace tyrefric::estimator::monitors::detail {
namespace {

using config::TableReader;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kLongTime = 3600.0;  // upper bound of every time setting [s]

double time_or(TableReader& r, const char* key, double fallback) { return r.number_in_or(key, 0.0, kLongTime, fallback); }

void read_tie_rod_offset(TableReader r, TieRodOffsetConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.straight_max_lateral_acceleration = r.positive_or("straight_max_lateral_acceleration_m_s2", c.straight_max_lateral_acceleration);
  c.straight_max_yaw_rate = r.positive_or("straight_max_yaw_rate_rad_s", c.straight_max_yaw_rate);
  c.straight_max_steering_wheel_angle =
      r.positive_or("straight_max_steering_wheel_angle_deg", c.straight_max_steering_wheel_angle / kDegToRad) * kDegToRad;
  c.min_speed = r.number_in_or("min_speed_m_s", 0.0, 100.0, c.min_speed);
  c.tracking_time_constant_s = r.positive_or("tracking_time_constant_s", c.tracking_time_constant_s);
  c.min_straight_time_s = time_or(r, "min_straight_time_s", c.min_straight_time_s);
  c.flag_threshold = r.positive_or("flag_threshold_n", c.flag_threshold);
  c.compensation_limit = r.positive_or("compensation_limit_n", c.compensation_limit);
  if (!(c.compensation_limit >= c.flag_threshold)) {
    r.fail("compensation_limit_n", "expected a value >= flag_threshold_n (" + std::to_string(c.flag_threshold) +
                                       "), got " + std::to_string(c.compensation_limit));
  }
  c.residual_time_constant_s = r.positive_or("residual_time_constant_s", c.residual_time_constant_s);
  c.residual_persistence_s = time_or(r, "residual_persistence_s", c.residual_persistence_s);
  c.clear_s = time_or(r, "clear_s", c.clear_s);
  r.finish();
}

void read_trend(TableReader r, TieRodTrendConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.filter_time_constant_s = r.positive_or("filter_time_constant_s", c.filter_time_constant_s);
  c.min_lateral_acceleration = r.positive_or("min_lateral_acceleration_m_s2", c.min_lateral_acceleration);
  c.max_steering_rate = r.positive_or("max_steering_rate_deg_s", c.max_steering_rate / kDegToRad) * kDegToRad;
  c.max_drift_rate = r.positive_or("max_drift_rate_n_s", c.max_drift_rate);
  c.persistence_s = time_or(r, "persistence_s", c.persistence_s);
  c.clear_s = time_or(r, "clear_s", c.clear_s);
  r.finish();
}

void read_clipping(TableReader r, TieRodClippingConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.margin_v = r.number_in_or("margin_v", 0.0, 100.0, c.margin_v);
  c.hold_s = time_or(r, "hold_s", c.hold_s);
  r.finish();
}

void read_reset(TableReader r, AmplifierResetConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.zero_band = r.number_in_or("zero_band_n", 0.0, 1e6, c.zero_band);
  c.min_duration_s = r.positive_or("min_duration_s", c.min_duration_s);
  c.min_lateral_acceleration = r.positive_or("min_lateral_acceleration_m_s2", c.min_lateral_acceleration);
  c.settle_s = time_or(r, "settle_s", c.settle_s);
  c.relearn_offset_after_reset = r.boolean_or("relearn_offset_after_reset", c.relearn_offset_after_reset);
  r.finish();
}

void read_wheel_load(TableReader r, WheelLoadPlausibilityConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.sum_tolerance_fraction = r.number_in_or("sum_tolerance_fraction", 0.0, 10.0, c.sum_tolerance_fraction);
  c.transfer_tolerance_fraction = r.number_in_or("transfer_tolerance_fraction", 0.0, 10.0, c.transfer_tolerance_fraction);
  c.persistence_s = time_or(r, "persistence_s", c.persistence_s);
  c.clear_s = time_or(r, "clear_s", c.clear_s);
  r.finish();
}

void read_left_right(TableReader r, LeftRightConsistencyConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.disagreement_threshold = r.number_in_or("disagreement_threshold", 0.0, 10.0, c.disagreement_threshold);
  c.max_sample_std = r.number_in_or("max_sample_std", 0.001, 10.0, c.max_sample_std);
  c.filter_time_constant_s = r.positive_or("filter_time_constant_s", c.filter_time_constant_s);
  c.max_estimate_age_s = r.positive_or("max_estimate_age_s", c.max_estimate_age_s);
  c.persistence_s = r.positive_or("persistence_s", c.persistence_s);
  c.clear_s = time_or(r, "clear_s", c.clear_s);
  c.bristle_stiffness = r.positive_or("bristle_stiffness_n_per_m2", c.bristle_stiffness);
  c.learn_bristle_stiffness = r.boolean_or("learn_bristle_stiffness", c.learn_bristle_stiffness);
  c.learning_time_constant_s = r.positive_or("learning_time_constant_s", c.learning_time_constant_s);
  c.min_slip_angle = r.number_in_or("min_slip_angle_deg", 0.0, 45.0, c.min_slip_angle / kDegToRad) * kDegToRad;
  c.force_balance_tolerance_fraction =
      r.number_in_or("force_balance_tolerance_fraction", 0.0, 10.0, c.force_balance_tolerance_fraction);
  c.mu_split_blocks = r.boolean_or("mu_split_blocks", c.mu_split_blocks);
  c.inconsistent_blocks = r.boolean_or("inconsistent_blocks", c.inconsistent_blocks);
  r.finish();
}

void read_input_health(TableReader r, InputHealthConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.stuck_time_s = r.positive_or("stuck_time_s", c.stuck_time_s);
  c.jump_hold_s = time_or(r, "jump_hold_s", c.jump_hold_s);
  c.rate_window_s = time_or(r, "rate_window_s", c.rate_window_s);
  c.max_gap_s = r.positive_or("max_gap_s", c.max_gap_s);
  c.time_fault_hold_s = time_or(r, "time_fault_hold_s", c.time_fault_hold_s);
  c.steering_wheel_angle_max_rate =
      r.positive_or("steering_wheel_angle_max_rate_deg_s", c.steering_wheel_angle_max_rate / kDegToRad) * kDegToRad;
  c.ay_max_rate = r.positive_or("ay_max_rate_m_s3", c.ay_max_rate);
  c.yaw_rate_max_rate = r.positive_or("yaw_rate_max_rate_rad_s2", c.yaw_rate_max_rate);
  c.vx_sensor_max_rate = r.positive_or("vx_sensor_max_rate_m_s2", c.vx_sensor_max_rate);
  c.vy_sensor_max_rate = r.positive_or("vy_sensor_max_rate_m_s2", c.vy_sensor_max_rate);
  c.tie_rod_force_max_rate = r.positive_or("tie_rod_force_max_rate_n_s", c.tie_rod_force_max_rate);
  c.arm_angle_max_rate = r.positive_or("arm_angle_max_rate_deg_s", c.arm_angle_max_rate / kDegToRad) * kDegToRad;
  c.wheel_speed_max_rate = r.positive_or("wheel_speed_max_rate_rad_s2", c.wheel_speed_max_rate);
  r.finish();
}

void read_kinematics(TableReader r, KinematicConsistencyConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.filter_time_constant_s = r.positive_or("filter_time_constant_s", c.filter_time_constant_s);
  c.abs_tolerance = r.number_in_or("abs_tolerance_m_s2", 0.0, 100.0, c.abs_tolerance);
  c.rel_tolerance = r.number_in_or("rel_tolerance_fraction", 0.0, 10.0, c.rel_tolerance);
  c.min_speed = r.number_in_or("min_speed_m_s", 0.0, 100.0, c.min_speed);
  c.persistence_s = time_or(r, "persistence_s", c.persistence_s);
  c.clear_s = time_or(r, "clear_s", c.clear_s);
  r.finish();
}

void read_slip(TableReader r, LongitudinalSlipConfig& c) {
  c.enabled = r.boolean_or("enabled", c.enabled);
  c.max_slip_ratio = r.positive_or("max_slip_ratio", c.max_slip_ratio);
  c.max_drive_torque = r.positive_or("max_drive_torque_nm", c.max_drive_torque);
  c.min_speed = r.number_in_or("min_speed_m_s", 0.0, 100.0, c.min_speed);
  c.hold_s = time_or(r, "hold_s", c.hold_s);
  r.finish();
}

}  // namespace

MonitorsConfig read_monitors_config(std::optional<TableReader> section) {
  MonitorsConfig c;
  if (!section) return c;
  TableReader& r = *section;
  c.max_valid_std = r.positive_or("max_valid_std", c.max_valid_std);
  if (auto t = r.table_if("tie_rod_offset")) read_tie_rod_offset(*t, c.tie_rod_offset);
  if (auto t = r.table_if("tie_rod_trend")) read_trend(*t, c.tie_rod_trend);
  if (auto t = r.table_if("tie_rod_clipping")) read_clipping(*t, c.tie_rod_clipping);
  if (auto t = r.table_if("amplifier_reset")) read_reset(*t, c.amplifier_reset);
  if (auto t = r.table_if("wheel_load")) read_wheel_load(*t, c.wheel_load);
  if (auto t = r.table_if("left_right")) read_left_right(*t, c.left_right);
  if (auto t = r.table_if("input_health")) read_input_health(*t, c.input_health);
  if (auto t = r.table_if("kinematics")) read_kinematics(*t, c.kinematics);
  if (auto t = r.table_if("longitudinal_slip")) read_slip(*t, c.longitudinal_slip);
  r.finish();
  return c;
}

}  // namespace tyrefric::estimator::monitors::detail
