#include "tyrefric/vehicle/velocity.hpp"

namespace tyrefric::vehicle {

PlanarVelocity cg_velocity(double vx_sensor, double vy_sensor, double yaw_rate,
                           const Eigen::Vector2d& p) noexcept {
  return {vx_sensor + yaw_rate * p.y(), vy_sensor - yaw_rate * p.x()};  // docs/method.md 2
}

PlanarVelocity sensor_velocity(double vx_cg, double vy_cg, double yaw_rate, const Eigen::Vector2d& p) noexcept {
  return {vx_cg - yaw_rate * p.y(), vy_cg + yaw_rate * p.x()};
}

}  // namespace tyrefric::vehicle
