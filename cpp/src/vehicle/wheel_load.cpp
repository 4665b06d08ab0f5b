#include "tyrefric/vehicle/wheel_load.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tyrefric/detail/interpolation.hpp"

namespace tyrefric::vehicle {

WheelLoadTable::WheelLoadTable(std::vector<double> arm_angles, std::vector<double> loads, double valid_min,
                               double valid_max)
    : arm_angles_(std::move(arm_angles)), loads_(std::move(loads)), valid_min_(valid_min), valid_max_(valid_max) {
  if (arm_angles_.size() < 2 || arm_angles_.size() != loads_.size()) {
    throw std::invalid_argument("sensors.wheel_load: expected arm_angle_deg and wheel_load_kg of equal length >= 2, got " +
                                std::to_string(arm_angles_.size()) + " and " + std::to_string(loads_.size()));
  }
  for (std::size_t i = 1; i < loads_.size(); ++i) {
    if (!(arm_angles_[i] > arm_angles_[i - 1])) {
      throw std::invalid_argument("sensors.wheel_load.arm_angle_deg: expected strictly increasing values");
    }
    if (!(loads_[i] > loads_[i - 1])) {
      throw std::invalid_argument("sensors.wheel_load.wheel_load_kg: expected strictly increasing values "
                                  "(more bump, more load), element " + std::to_string(i) + " is not");
    }
  }
  if (!(valid_min_ >= 0.0 && valid_min_ < valid_max_)) {
    throw std::invalid_argument("sensors.wheel_load.valid_kg: expected 0 <= min < max");
  }
}

WheelLoad WheelLoadTable::load(double arm_angle) const noexcept {
  if (!std::isfinite(arm_angle)) return {0.0, true};
  const auto r = detail::interpolate(arm_angles_, loads_, arm_angle);
  return {r.value, r.clamped || r.value < valid_min_ || r.value > valid_max_};
}

double WheelLoadTable::arm_angle(double fz) const noexcept {
  // Beyond the table the arm keeps the table's edge slope (a real sensor keeps turning; the
  // estimator flags such loads as outside the calibrated range).
  const std::size_t n = loads_.size();
  if (fz < loads_.front()) {
    return arm_angles_[0] + (fz - loads_[0]) * (arm_angles_[1] - arm_angles_[0]) / (loads_[1] - loads_[0]);
  }
  if (fz > loads_.back()) {
    return arm_angles_[n - 1] + (fz - loads_[n - 1]) * (arm_angles_[n - 1] - arm_angles_[n - 2]) / (loads_[n - 1] - loads_[n - 2]);
  }
  return detail::interpolate(loads_, arm_angles_, fz).value;
}

FrontWheelLoads load_transfer_wheel_loads(const VehicleParameters& p, double ay) noexcept {
  const double static_wheel = 0.5 * p.mass * kStandardGravity * p.cg_to_rear_axle / p.wheelbase();
  const double transfer = p.mass * ay * p.cg_height / p.track_width * p.front_roll_stiffness_share;  // docs/method.md 2
  return {static_wheel - transfer, static_wheel + transfer};
}

}  // namespace tyrefric::vehicle
