#pragma once
// The estimator's data contract, written once: every input signal, every output column and
// every validity flag, with its unit and meaning. Everything else is generated from these
// tables: the SensorSample / WheelState / VehicleState fields and the Signal / Flag enums
// (friction_estimator.hpp, flags.hpp), the column descriptors (estimator/columns.hpp) that
// the CSV writers, the CAN output encoder, the Python bindings and tyrefric's Python
// constants iterate, and the names the [can.signals.<input>] mapping accepts.
//
// Adding an output is one line in TYREFRIC_WHEEL_OUTPUTS (a per-wheel value: columns
// <name>_fl and <name>_fr) or TYREFRIC_VEHICLE_OUTPUTS; the estimator then sets the field.
// This header holds data only (X-macros: each table calls X once per row); it is not the
// place for logic.

// Input signals (docs/method.md 1), in the bit order of SensorSample::stale_signals: rows are
// only ever appended. X(name, presence, unit, description); presence is `required` (a
// missing input is an error) or `optional` (NaN = not available).
#define TYREFRIC_INPUT_SIGNALS(X)                                                                         \
  X(t, required, "s", "time stamp")                                                                       \
  X(steering_wheel_angle, required, "rad", "steering-wheel angle")                                        \
  X(ay, required, "m/s^2", "lateral acceleration at the CG")                                              \
  X(yaw_rate, required, "rad/s", "yaw rate")                                                              \
  X(vx_sensor, required, "m/s", "optical sensor, longitudinal velocity")                                  \
  X(vy_sensor, required, "m/s", "optical sensor, lateral velocity")                                       \
  X(tie_rod_force_fl, required, "N", "front-left tie-rod force, tension > 0")                             \
  X(tie_rod_force_fr, required, "N", "front-right tie-rod force, tension > 0")                            \
  X(arm_angle_fl, required, "rad", "front-left lower control-arm angle, bump > 0")                        \
  X(arm_angle_fr, required, "rad", "front-right lower control-arm angle, bump > 0")                       \
  X(wheel_speed_fl, optional, "rad/s", "wheel speed (longitudinal-slip monitor)")                         \
  X(wheel_speed_fr, optional, "rad/s", "wheel speed (longitudinal-slip monitor)")                         \
  X(wheel_speed_rl, optional, "rad/s", "wheel speed (longitudinal-slip monitor)")                         \
  X(wheel_speed_rr, optional, "rad/s", "wheel speed (longitudinal-slip monitor)")                         \
  X(drive_torque, optional, "N m", "front-axle drive (+) / brake (-) torque (longitudinal-slip monitor)")

// Per-wheel outputs, in column order (each gives <name>_fl, <name>_fr).
// X(name, unit, can_signal, description); can_signal is the DBC signal suffix of
// estimator_output.dbc (FL_<can_signal>, FR_<can_signal>) or nullptr when not transmitted.
#define TYREFRIC_WHEEL_OUTPUTS(X)                                                                         \
  X(mu_potential, "-", "MuPotential", "fused friction potential")                                        \
  X(mu_potential_std, "-", "MuPotentialStd", "fused friction potential, 1 sigma")                        \
  X(mu_potential_mz, "-", nullptr, "this sample's friction potential, Mz route")                         \
  X(mu_potential_fy, "-", nullptr, "this sample's friction potential, Fy route")                         \
  X(mu_potential_sample_std, "-", nullptr, "this sample's friction potential, 1 sigma")                  \
  X(time_since_update, "s", "TimeSinceUpdate", "since the fused estimate last took a sample")            \
  X(mu_used, "-", "MuUsed", "utilised friction |Fy|/Fz")                                                 \
  X(mu_available, "-", nullptr, "fused mu_potential - mu_used")                                          \
  X(adhesion_fraction, "-", "AdhesionFraction", "lambda, adhesion share of the contact length")          \
  X(transition_point, "m", nullptr, "x_t, adhesion/sliding transition point")                            \
  X(trail, "m", nullptr, "pneumatic trail t = -Mz/Fy")                                                   \
  X(half_contact_length, "m", nullptr, "half contact length a used by the inversion")                    \
  X(fz, "N", nullptr, "wheel load")                                                                      \
  X(fy, "N", nullptr, "lateral force (bicycle model, shared by slip angle or by load)")                  \
  X(mz_total, "N m", nullptr, "moment about the steering axis from the tie rod")                         \
  X(mz_caster, "N m", nullptr, "caster moment")                                                          \
  X(mz_vertical, "N m", nullptr, "absolute wheel-load moment at the contact point")                      \
  X(mz_pneumatic, "N m", nullptr, "pneumatic moment about the steering axis")                            \
  X(mz_tyre, "N m", nullptr, "aligning moment Mz")                                                       \
  X(caster, "rad", nullptr, "caster angle")                                                              \
  X(kingpin, "rad", nullptr, "kingpin inclination")                                                      \
  X(tie_rod_lever_arm, "m", nullptr, "tie-rod lever arm about the steering axis")                        \
  X(zero_slip_trail_learned, "m", nullptr, "learned zero-slip trail at this load, 0 = none")              \
  X(mu_potential_lower, "-", nullptr, "this sample's lower bound on mu: mu_used - k sigma, >= 0")        \
  X(slip_angle, "rad", nullptr, "this wheel's own slip angle alpha_i")                                   \
  X(lateral_force_share, "-", nullptr, "Fy_i / Fy_F, this wheel's share of the axle force")

// Vehicle-level outputs, in column order. X(name, unit, description).
#define TYREFRIC_VEHICLE_OUTPUTS(X)                                              \
  X(steering_angle, "rad", "front wheel steer angle delta")                      \
  X(vx, "m/s", "longitudinal velocity at the CG")                                \
  X(vy, "m/s", "lateral velocity at the CG")                                     \
  X(sideslip_angle, "rad", "vehicle sideslip angle beta")                        \
  X(slip_angle_front, "rad", "front axle slip angle alpha_F")                    \
  X(slip_angle_rear, "rad", "rear axle slip angle alpha_R")                      \
  X(fy_front, "N", "front axle lateral force")                                   \
  X(fy_rear, "N", "rear axle lateral force")                                     \
  X(yaw_acceleration, "rad/s^2", "yaw acceleration (filtered derivative)")

// Validity flags (docs/method.md 6): X(name, bit, role, description). The numbers are stable
// (they cross into Python, logged data and the CAN output). role: `info` (informational),
// `regime` (not observable on this sample: blocks the fusion, not a fault), `fault` (blocks,
// and the fused estimate becomes "unknown": estimate_invalid).
#define TYREFRIC_FLAGS(X)                                                                                        \
  X(insufficient_excitation, 0, regime,                                                                          \
    "lambda > lambda_max, mu_used or |Fy| too small, or the estimate unbounded above at this excitation: "       \
    "not observable")                                                                                            \
  X(full_sliding, 1, info, "lambda < lambda_min: mu_potential = mu_used (Fy route only)")                       \
  X(inconsistent_sign, 2, regime, "t < 0: Mz does not oppose the slip; sample rejected")                         \
  X(trail_above_adhesion_limit, 3, regime, "t/a > 1/3: lambda clamped to 1, not observable")                     \
  X(low_speed, 4, regime, "vx below the configured minimum speed")                                               \
  X(stale_input, 5, fault, "a signal is older than the timeout, or a time-stamp gap")                            \
  X(input_out_of_range, 6, fault, "non-finite input, outside a sensor/table range, bad geometry")                \
  X(wheel_load_out_of_range, 7, fault, "wheel load outside the calibrated range (or <= 0)")                      \
  X(half_length_extrapolated, 8, info, "contact-length table clamped")                                           \
  X(outlier_rejected, 9, info, "the fusion's gate, or a trail contradicting the estimate since its last update")\
  X(fusion_reacquired, 10, info, "the fusion restarted at a persistent new level")                               \
  X(half_length_learned, 11, info, "a came from the online t0 learner")                                          \
  X(measurement_accepted, 12, info, "the fused estimate was updated")                                            \
  X(tie_rod_offset_compensated, 13, info, "a straight-line tie-rod offset is subtracted")                        \
  X(tie_rod_offset_drift, 14, fault, "tie-rod offset beyond the compensation limit or moving")                   \
  X(tie_rod_clipping, 15, fault, "tie-rod amplifier output near its +/- range")                                  \
  X(amplifier_reset, 16, fault, "charge-amplifier reset (or its zero not yet re-learned)")                       \
  X(wheel_load_implausible, 17, fault, "Fz sum vs static axle load or Fz difference vs ay implausible")          \
  X(mu_split, 18, info, "persistent left/right difference consistent with the force balance")                    \
  X(left_right_inconsistent, 19, info, "persistent left/right difference a surface cannot explain")              \
  X(signal_stuck, 20, fault, "an input unchanged while others move")                                             \
  X(signal_jump, 21, fault, "an input changed faster than physically possible")                                  \
  X(time_base_fault, 22, fault, "time stamp backwards/repeated, or a gap")                                       \
  X(longitudinal_slip, 23, fault, "drive/brake slip or torque: pure-lateral model invalid")                      \
  X(estimate_invalid, 24, info, "the fused mu_potential is unknown: a fault is active or sigma too large")       \
  X(kinematics_inconsistent, 25, fault, "ay != dvy/dt + vx r: yaw rate, ay or the optical sensor wrong")          \
  X(surface_change, 26, info, "the change detector fired: the estimate re-opened from the prior")                \
  X(moment_jump, 27, info, "the tyre moment jumped from its last samples' mean: this sample's estimate is unknown")
// mu_split and left_right_inconsistent become blocking (and left_right_inconsistent a fault)
// only where [estimator.monitors.left_right] says so (mu_split_blocks, inconsistent_blocks).
