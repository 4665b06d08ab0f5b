#pragma once
// The single-track (bicycle) model of thesis 6.1-6.7 (docs/method.md 2): axle lateral forces from
// lateral acceleration and yaw acceleration, slip angles, and the split of the front-axle force
// to the two front wheels by wheel load. Assumptions (the thesis'): no load transfer inside the
// model, small angles, constant forward speed, one slip angle per axle.

namespace tyrefric::vehicle {

struct VehicleParameters {
  double mass = 0.0;                        // m [kg]
  double yaw_inertia = 0.0;                 // I_z [kg m^2]
  double cg_to_front_axle = 0.0;            // l_F [m]
  double cg_to_rear_axle = 0.0;             // l_R [m]
  double cg_height = 0.0;                   // h [m]
  double track_width = 0.0;                 // t_w (front) [m]
  double front_roll_stiffness_share = 0.6;  // k_F [-]
  double wheelbase() const noexcept { return cg_to_front_axle + cg_to_rear_axle; }
};

struct AxleLateralForces {
  double front = 0.0;  // Fy_F [N]
  double rear = 0.0;   // Fy_R [N]
};

// m ay = Fy_F cos(delta) + Fy_R,  I_z r_dot = l_F Fy_F cos(delta) - l_R Fy_R  (docs/method.md 2).
AxleLateralForces axle_lateral_forces(const VehicleParameters& p, double ay, double yaw_acceleration,
                                      double steering_angle) noexcept;

struct SlipAngles {
  double sideslip = 0.0;  // beta = vy/vx [rad]
  double front = 0.0;     // alpha_F = delta - (vy + l_F r)/vx [rad]
  double rear = 0.0;      // alpha_R = -(vy - l_R r)/vx [rad]
};

// Small-angle slip angles (thesis 6.7). vx must be > 0; for |vx| below 1e-3 m/s all are 0
// (the estimator flags low speed long before that).
SlipAngles slip_angles(const VehicleParameters& p, double vx, double vy, double yaw_rate,
                       double steering_angle) noexcept;

struct WheelLateralForces {
  double left = 0.0;   // [N]
  double right = 0.0;  // [N]
};

// Fy_fl = Fy_F Fz_fl/(Fz_fl + Fz_fr), likewise right (thesis 6.6). Loads <= 0 give an even split.
WheelLateralForces split_by_load(double axle_force, double fz_left, double fz_right) noexcept;

}  // namespace tyrefric::vehicle
