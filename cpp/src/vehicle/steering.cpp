#include "tyrefric/vehicle/steering.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tyrefric/detail/interpolation.hpp"

namespace tyrefric::vehicle {

WheelSteerAngles wheel_steer_angles(double delta, const WheelAlignment& alignment, double fy_left,
                                    double fy_right) noexcept {
  const double c = alignment.compliance_steer;
  const double left = std::isfinite(fy_left) ? fy_left : 0.0;  // an unknown force steers nothing
  const double right = std::isfinite(fy_right) ? fy_right : 0.0;
  return {delta - alignment.toe_in - c * left, delta + alignment.toe_in - c * right};
}

SteeringModel::SteeringModel(double ratio) : ratio_(ratio) {
  if (!(std::isfinite(ratio) && ratio > 0.0)) {
    throw std::invalid_argument("steering.ratio: expected a number > 0, got " + std::to_string(ratio));
  }
}

SteeringModel::SteeringModel(std::vector<double> steering_wheel_angles, std::vector<double> wheel_angles)
    : swa_(std::move(steering_wheel_angles)), delta_(std::move(wheel_angles)) {
  if (swa_.size() < 2 || swa_.size() != delta_.size()) {
    throw std::invalid_argument("steering: expected steering_wheel_angle_deg and wheel_angle_deg of equal length >= 2, got " +
                                std::to_string(swa_.size()) + " and " + std::to_string(delta_.size()));
  }
  for (std::size_t i = 1; i < swa_.size(); ++i) {
    if (!(swa_[i] > swa_[i - 1]) || !(delta_[i] > delta_[i - 1])) {
      throw std::invalid_argument("steering: the steering table must be strictly increasing in both columns (element " +
                                  std::to_string(i) + ")");
    }
  }
  ratio_ = (swa_.back() - swa_.front()) / (delta_.back() - delta_.front());  // mean ratio, for information
}

SteeringAngle SteeringModel::wheel_angle(double swa) const noexcept {
  if (!std::isfinite(swa)) return {0.0, true};
  if (swa_.empty()) return {swa / ratio_, false};
  const auto r = detail::interpolate(swa_, delta_, swa);
  return {r.value, r.clamped};
}

SteeringAngle SteeringModel::steering_wheel_angle(double delta) const noexcept {
  if (!std::isfinite(delta)) return {0.0, true};
  if (swa_.empty()) return {delta * ratio_, false};
  const auto r = detail::interpolate(delta_, swa_, delta);
  return {r.value, r.clamped};
}

}  // namespace tyrefric::vehicle
