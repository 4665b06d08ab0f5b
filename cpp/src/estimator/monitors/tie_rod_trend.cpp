#include "tyrefric/estimator/monitors/tie_rod_trend.hpp"

#include <cmath>

namespace tyrefric::estimator::monitors {

TieRodTrendMonitor::TieRodTrendMonitor(const TieRodTrendConfig& config) noexcept
    : config_(config), gain_(config.filter_time_constant_s), debounce_(config.persistence_s, config.clear_s) {}

void TieRodTrendMonitor::reset() noexcept {
  force_ = ay_ = swa_ = force_rate_ = ay_rate_ = swa_rate_ = residual_rate_ = 0.0;
  started_ = false;
  debounce_.reset();
}

bool TieRodTrendMonitor::update(double dt, double force, double ay, double steering_wheel_angle) noexcept {
  if (!config_.enabled) return false;
  if (!std::isfinite(force) || !std::isfinite(ay) || !std::isfinite(steering_wheel_angle)) {
    started_ = false;  // restart the filters after a gap in the data
    return debounce_.update(false, dt >= 0.0 ? dt : 0.0);
  }
  if (!started_ || !(dt > 0.0)) {
    if (!started_) {
      force_ = force, ay_ = ay, swa_ = steering_wheel_angle;
      force_rate_ = ay_rate_ = swa_rate_ = 0.0;
      started_ = true;
    }
    return debounce_.active();
  }
  const double g = gain_(dt);
  // First-order low-pass, then its backward difference low-passed again (a smoothed rate).
  auto track = [g, dt](double& value, double& rate, double x) noexcept {
    const double previous = value;
    value += g * (x - value);
    rate += g * ((value - previous) / dt - rate);
  };
  track(force_, force_rate_, force);
  track(ay_, ay_rate_, ay);
  track(swa_, swa_rate_, steering_wheel_angle);
  const bool cornering = std::fabs(ay_) >= config_.min_lateral_acceleration &&
                         std::fabs(swa_rate_) <= config_.max_steering_rate;
  residual_rate_ = cornering ? force_rate_ - force_ / ay_ * ay_rate_ : 0.0;
  return debounce_.update(cornering && std::fabs(residual_rate_) > config_.max_drift_rate, dt);
}

}  // namespace tyrefric::estimator::monitors
