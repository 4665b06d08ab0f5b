#pragma once
// Configuration of the estimator's plausibility monitors, the [estimator.monitors] section of
// the configuration file (keys and defaults in docs/monitors.md). SI inside: the file's
// _deg/_kmh keys are converted on reading. Every field has a default so the section and each
// of its sub-tables is optional.
namespace tyrefric::estimator::monitors {

struct TieRodOffsetConfig {
  bool enabled = true;
  double straight_max_lateral_acceleration = 0.4;  // |ay| below this counts as straight [m/s^2]
  double straight_max_yaw_rate = 0.02;             // |r| below [rad/s]
  double straight_max_steering_wheel_angle = 0.07; // |SWA| below [rad] (4 deg)
  double min_speed = 8.0;                          // straight driving only above this vx [m/s]
  double tracking_time_constant_s = 1.0;           // low-pass of the straight-line force [s]
  double min_straight_time_s = 0.5;                // straight time before the offset is trusted [s]
  double flag_threshold = 60.0;                    // |offset| above: flagged (compensated) [N]
  double compensation_limit = 400.0;               // |offset| beyond: fault, not compensated [N]
  double residual_time_constant_s = 0.1;           // fast low-pass of the residual [s]
  double residual_persistence_s = 0.2;             // residual beyond the threshold this long: drift [s]
  double clear_s = 0.5;                            // the drift flag clears after this [s]
};

struct TieRodTrendConfig {
  bool enabled = true;
  double filter_time_constant_s = 0.2;       // low-pass of the signals and of their rates [s]
  double min_lateral_acceleration = 2.0;     // only in a corner, |ay| above this [m/s^2]
  double max_steering_rate = 0.05;           // steady steering: |d SWA/dt| below this [rad/s]
  double max_drift_rate = 80.0;              // |residual rate| above this is a drift [N/s]
  double persistence_s = 0.1;                // [s]
  double clear_s = 0.5;                      // [s]
};

struct TieRodClippingConfig {
  bool enabled = true;
  double margin_v = 0.2;  // |U| >= range - margin counts as clipped [V]
  double hold_s = 0.1;    // the flag stays this long after the last clipped sample [s]
};

struct AmplifierResetConfig {
  bool enabled = true;
  double zero_band = 0.0;                // |F| at or below this is "held at zero"; 0 = one ADC step [N]
  double min_duration_s = 0.05;          // held at zero this long while cornering: a reset [s]
  double min_lateral_acceleration = 1.0; // only while |ay| above this (a real force is expected) [m/s^2]
  double settle_s = 0.2;                 // flag held this long after the output moves again [s]
  bool relearn_offset_after_reset = true; // keep the flag until the offset monitor re-learned the zero
};

struct WheelLoadPlausibilityConfig {
  bool enabled = true;
  double sum_tolerance_fraction = 0.25;     // |Fz_fl + Fz_fr - static| above this share of static [-]
  double transfer_tolerance_fraction = 0.25;// |(Fz_fr - Fz_fl) - 2 dFz(ay)| above this share of static [-]
  double persistence_s = 0.2;               // [s]
  double clear_s = 0.3;                     // [s]
};

struct LeftRightConsistencyConfig {
  bool enabled = true;
  double disagreement_threshold = 0.2;         // |mu_fl - mu_fr| above this is a disagreement [-]
  // A per-sample mu whose own sigma exceeds this is no left/right evidence: at low and middle
  // utilisation the inversion is ill-conditioned (sample sigma 0.1-0.5), and filtering such
  // samples made the flag fire on 90-100 % of homogeneous drives, i.e. it carried no information.
  double max_sample_std = 0.1;                  // [-]
  double filter_time_constant_s = 0.3;         // low-pass of each wheel's per-sample mu [s]
  double max_estimate_age_s = 1.0;             // a wheel's filtered mu counts only this long after its last valid sample [s]
  double persistence_s = 0.5;                  // [s]
  double clear_s = 0.5;                        // [s]
  double bristle_stiffness = 8.8e6;            // c_p of the brush model, initial value [N/m^2]
  bool learn_bristle_stiffness = true;         // adapt c_p while both wheels agree
  double learning_time_constant_s = 5.0;       // [s]
  double min_slip_angle = 0.01;                // |alpha_F| below: no classification, no learning [rad]
  double force_balance_tolerance_fraction = 0.03;  // allowed |K_common / K(alpha_F) - 1| [-] (the test is weak: keep it tight)
  bool mu_split_blocks = false;                // true: a mu-split also stops the fusion
  // true: an inconsistent disagreement stops the fusion and makes the estimate unknown. Off by
  // default: with the brush inversion on a real tyre the wheels' estimates disagree on a
  // homogeneous surface by the model's bias (issue 8, load split), which this test cannot tell
  // from a fault; turn it on once the characteristic is calibrated (docs/monitors.md).
  bool inconsistent_blocks = false;
};

struct InputHealthConfig {
  bool enabled = true;
  double stuck_time_s = 0.5;        // unchanged this long while another signal moves: stuck [s]
  double jump_hold_s = 0.1;         // a jump flag stays this long [s]
  double rate_window_s = 0.02;      // steps shorter than this are judged over this time (noise) [s]
  double max_gap_s = 0.05;          // a time step longer than this is a gap [s]
  double time_fault_hold_s = 0.1;   // the time-base flag stays this long [s]
  // Largest physical rate of change per signal (jumps beyond are faults).
  double steering_wheel_angle_max_rate = 15.0;  // [rad/s]
  double ay_max_rate = 150.0;                   // [m/s^3]
  double yaw_rate_max_rate = 5.0;               // [rad/s^2]
  double vx_sensor_max_rate = 20.0;             // [m/s^2]
  double vy_sensor_max_rate = 20.0;             // [m/s^2]
  double tie_rod_force_max_rate = 150000.0;     // [N/s]
  double arm_angle_max_rate = 3.0;              // [rad/s]
  double wheel_speed_max_rate = 400.0;          // [rad/s^2]
};

struct KinematicConsistencyConfig {
  bool enabled = true;
  double filter_time_constant_s = 0.3;  // low-pass of the residual ay - (dvy/dt + vx r) [s]
  double abs_tolerance = 0.25;          // [m/s^2] (fault-free simulated drives: |residual| <= 0.19)
  double rel_tolerance = 0.02;          // share of |ay| [-]
  double min_speed = 5.0;               // [m/s]
  double persistence_s = 0.2;           // [s]
  double clear_s = 0.3;                 // [s]
};

struct LongitudinalSlipConfig {
  bool enabled = true;
  double max_slip_ratio = 0.04;     // |kappa| of a front wheel above: longitudinal slip [-]
  double max_drive_torque = 200.0;  // |drive/brake torque| at the front axle above [N m]
  double min_speed = 3.0;           // slip ratio only above this vx [m/s]
  double hold_s = 0.3;              // the flag stays this long after the last slipping sample [s]
};

struct MonitorsConfig {
  double max_valid_std = 0.3;  // a fused mu_potential with a larger sigma is "unknown" (estimate_invalid) [-]
  TieRodOffsetConfig tie_rod_offset;
  TieRodTrendConfig tie_rod_trend;
  TieRodClippingConfig tie_rod_clipping;
  AmplifierResetConfig amplifier_reset;
  WheelLoadPlausibilityConfig wheel_load;
  LeftRightConsistencyConfig left_right;
  InputHealthConfig input_health;
  KinematicConsistencyConfig kinematics;
  LongitudinalSlipConfig longitudinal_slip;
};

}  // namespace tyrefric::estimator::monitors
