#pragma once
// Sharing the front axle's lateral force (bicycle model, docs/method.md 2) between the two front
// wheels from each wheel's own slip angle, load and friction estimate (docs/method.md 2,
// "Split by slip angle", beyond the thesis). The thesis splits by wheel load (thesis 6.6),
// which is wrong by 15-25 % on a real tyre: cornering stiffness grows less than in proportion
// to load, so the outer wheel's share is overestimated, and on a mu-split the low-mu wheel
// saturates. Here each wheel's force is predicted by a saturating tyre law
//   F_i = mu_i Fz_i (1 - lambda_i^3) sign(alpha_i),  lambda_i = 1 - C_i |tan alpha_i| / (3 mu_i Fz_i)
// (the brush's force curve with the wheel's own cornering stiffness C_i(Fz_i)), and the measured
// axle force is shared in the ratio of the predictions, so the sum stays the bicycle model's.
// Where the calibrated characteristic carries slip angles, its own force curve makes the
// predictions instead (tyre::TyreCharacteristic::lateral_force, split_by_predicted_forces).
// Common slip-angle errors (a steering-ratio or optical-sensor bias) scale both predictions
// alike and largely cancel in the ratio. Not a tyre model for the inversion: only the ratio is used.
//
// noexcept and allocation-free; where the predictions do not define a ratio (zero or opposite
// signs, non-finite input) it falls back to the load split and says so.
#include "tyrefric/vehicle/bicycle_model.hpp"

namespace tyrefric::vehicle {

// Slip angle of each front wheel from its own contact-point velocity (no small-angle
// assumption in the kinematics): alpha_i = delta_i - atan2(vy + l_F r, vx -/+ r t_w/2).
struct FrontWheelSlipAngles {
  double left = 0.0;   // [rad]
  double right = 0.0;  // [rad]
  bool valid = false;  // false below 1 mm/s forward speed or for non-finite input
};
FrontWheelSlipAngles front_wheel_slip_angles(const VehicleParameters& p, double vx, double vy, double yaw_rate,
                                             double steer_left, double steer_right) noexcept;

// The saturating force law above [N]; 0 for non-positive mu, Fz or stiffness.
double saturating_lateral_force(double slip_angle, double fz, double mu, double cornering_stiffness) noexcept;

struct WheelForceModelInput {
  double slip_angle = 0.0;           // [rad]
  double fz = 0.0;                   // [N]
  double mu = 1.0;                   // current friction estimate [-]
  double cornering_stiffness = 0.0;  // C(Fz) [N/rad]
};

struct LateralForceSplit {
  WheelLateralForces forces;
  double left_share = 0.5;     // Fy_l / Fy_F [-]
  bool by_slip_angle = false;  // false: the load split was used
};

LateralForceSplit split_by_slip_angle(double axle_force, const WheelForceModelInput& left,
                                      const WheelForceModelInput& right) noexcept;

// The same sharing from predictions made by any force law (a calibrated table's force curve,
// docs/characteristic.md): `predicted_*` [N] signed, `capacity_*` = mu Fz of each wheel [N] (the
// predictions must exceed 2 % of their sum to define a ratio), `fz_*` for the load-split fallback.
LateralForceSplit split_by_predicted_forces(double axle_force, double predicted_left, double predicted_right,
                                            double capacity_left, double capacity_right, double fz_left,
                                            double fz_right) noexcept;

}  // namespace tyrefric::vehicle
