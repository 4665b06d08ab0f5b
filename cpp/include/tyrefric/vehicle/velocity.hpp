#pragma once
// Velocity of the centre of gravity from the optical sensor mounted at p_s = (x_s, y_s) from
// the CG (docs/method.md 2): a rigid-body point moves with v_p = v_CG + r z x p, so
//   vx = vx_sensor + r*y_s,   vy = vy_sensor - r*x_s.
#include <Eigen/Core>

namespace tyrefric::vehicle {

struct PlanarVelocity {
  double vx = 0.0;  // [m/s]
  double vy = 0.0;  // [m/s]
};

// CG velocity from the sensor's velocity, the yaw rate r [rad/s] and its position [m].
PlanarVelocity cg_velocity(double vx_sensor, double vy_sensor, double yaw_rate,
                           const Eigen::Vector2d& sensor_position) noexcept;

// The inverse (for simulation): what the sensor reads for a given CG velocity.
PlanarVelocity sensor_velocity(double vx_cg, double vy_cg, double yaw_rate,
                               const Eigen::Vector2d& sensor_position) noexcept;

}  // namespace tyrefric::vehicle
