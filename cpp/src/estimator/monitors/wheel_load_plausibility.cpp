#include "tyrefric/estimator/monitors/wheel_load_plausibility.hpp"

#include <cmath>

#include "tyrefric/vehicle/wheel_load.hpp"

namespace tyrefric::estimator::monitors {

WheelLoadPlausibilityMonitor::WheelLoadPlausibilityMonitor(const WheelLoadPlausibilityConfig& config,
                                                           const vehicle::VehicleParameters& v, double valid_min,
                                                           double valid_max) noexcept
    : config_(config),
      // docs/method.md 2: static front-axle load m g l_R / L; lateral transfer m ay h k_F / t_w per wheel.
      static_axle_load_(v.mass * vehicle::kStandardGravity * v.cg_to_rear_axle / v.wheelbase()),
      transfer_per_ay_(v.mass * v.cg_height * v.front_roll_stiffness_share / v.track_width),
      valid_min_(valid_min),
      valid_max_(valid_max),
      debounce_(config.persistence_s, config.clear_s) {}

void WheelLoadPlausibilityMonitor::reset() noexcept { debounce_.reset(); }

WheelLoadStatus WheelLoadPlausibilityMonitor::update(double dt, double fz_left, double fz_right, double ay) noexcept {
  WheelLoadStatus s;
  if (!config_.enabled) return s;
  s.left_out_of_range = !(fz_left >= valid_min_ && fz_left <= valid_max_);
  s.right_out_of_range = !(fz_right >= valid_min_ && fz_right <= valid_max_);
  bool bad = false;
  if (std::isfinite(fz_left) && std::isfinite(fz_right) && std::isfinite(ay)) {
    s.sum_error = fz_left + fz_right - static_axle_load_;
    s.transfer_error = (fz_right - fz_left) - 2.0 * transfer_per_ay_ * ay;
    bad = std::fabs(s.sum_error) > config_.sum_tolerance_fraction * static_axle_load_ ||
          std::fabs(s.transfer_error) > config_.transfer_tolerance_fraction * static_axle_load_;
  } else {
    bad = true;  // a non-finite load cannot be plausible
  }
  s.implausible = debounce_.update(bad, dt);
  return s;
}

}  // namespace tyrefric::estimator::monitors
