#include "tyrefric/vehicle/lateral_force_split.hpp"

#include <cmath>

namespace tyrefric::vehicle {

FrontWheelSlipAngles front_wheel_slip_angles(const VehicleParameters& p, double vx, double vy, double yaw_rate,
                                             double steer_left, double steer_right) noexcept {
  FrontWheelSlipAngles out;
  if (!(vx >= 1e-3) || !std::isfinite(vy) || !std::isfinite(yaw_rate) || !std::isfinite(steer_left) ||
      !std::isfinite(steer_right)) {
    return out;
  }
  const double lateral = vy + p.cg_to_front_axle * yaw_rate;  // at the front axle
  const double half_track = 0.5 * p.track_width;
  out.left = steer_left - std::atan2(lateral, vx - yaw_rate * half_track);
  out.right = steer_right - std::atan2(lateral, vx + yaw_rate * half_track);
  out.valid = std::isfinite(out.left) && std::isfinite(out.right);
  return out;
}

double saturating_lateral_force(double slip_angle, double fz, double mu, double cornering_stiffness) noexcept {
  if (!(mu > 0.0 && fz > 0.0 && cornering_stiffness > 0.0) || !std::isfinite(slip_angle)) return 0.0;
  const double x = cornering_stiffness * std::fabs(std::tan(slip_angle)) / (3.0 * mu * fz);
  const double lambda = x >= 1.0 ? 0.0 : 1.0 - x;
  const double magnitude = mu * fz * (1.0 - lambda * lambda * lambda);
  return slip_angle >= 0.0 ? magnitude : -magnitude;
}

LateralForceSplit split_by_predicted_forces(double axle_force, double predicted_left, double predicted_right,
                                            double capacity_left, double capacity_right, double fz_left,
                                            double fz_right) noexcept {
  LateralForceSplit out;
  const double sum = predicted_left + predicted_right;
  // A ratio needs both predictions on the same side and large enough to be more than noise.
  const double floor = 0.02 * (capacity_left + capacity_right);
  if (std::isfinite(axle_force) && std::isfinite(sum) && predicted_left * predicted_right > 0.0 &&
      std::fabs(sum) > floor) {
    out.left_share = predicted_left / sum;
    out.forces = {axle_force * out.left_share, axle_force * (1.0 - out.left_share)};
    out.by_slip_angle = true;
    return out;
  }
  out.forces = split_by_load(axle_force, fz_left, fz_right);
  out.left_share = (fz_left > 0.0 && fz_right > 0.0) ? fz_left / (fz_left + fz_right) : 0.5;
  return out;
}

LateralForceSplit split_by_slip_angle(double axle_force, const WheelForceModelInput& left,
                                      const WheelForceModelInput& right) noexcept {
  return split_by_predicted_forces(
      axle_force, saturating_lateral_force(left.slip_angle, left.fz, left.mu, left.cornering_stiffness),
      saturating_lateral_force(right.slip_angle, right.fz, right.mu, right.cornering_stiffness), left.mu * left.fz,
      right.mu * right.fz, left.fz, right.fz);
}

}  // namespace tyrefric::vehicle
