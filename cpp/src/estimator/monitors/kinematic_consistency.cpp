#include "tyrefric/estimator/monitors/kinematic_consistency.hpp"

#include <cmath>

namespace tyrefric::estimator::monitors {

KinematicConsistencyMonitor::KinematicConsistencyMonitor(const KinematicConsistencyConfig& config) noexcept
    : config_(config), gain_(config.filter_time_constant_s), debounce_(config.persistence_s, config.clear_s) {}

void KinematicConsistencyMonitor::reset() noexcept {
  vy_ = residual_ = ay_ = 0.0;
  started_ = false;
  debounce_.reset();
}

bool KinematicConsistencyMonitor::update(double dt, double ay, double yaw_rate, double vx, double vy) noexcept {
  if (!config_.enabled) return false;
  if (!(dt >= 0.0)) dt = 0.0;
  if (!std::isfinite(ay) || !std::isfinite(yaw_rate) || !std::isfinite(vx) || !std::isfinite(vy)) {
    started_ = false;  // restart after non-finite data (other monitors flag it)
    return debounce_.update(false, dt);
  }
  if (!started_ || !(dt > 0.0)) {
    if (!started_) {
      vy_ = vy, ay_ = ay, residual_ = 0.0;
      started_ = true;
    }
    return debounce_.active();
  }
  const double dvy = (vy - vy_) / dt;
  vy_ = vy;
  const double g = gain_(dt);
  residual_ += g * ((ay - (dvy + vx * yaw_rate)) - residual_);  // docs/method.md 2: ay = dvy/dt + vx r
  ay_ += g * (ay - ay_);
  const bool moving = vx >= config_.min_speed;
  const double tolerance = config_.abs_tolerance + config_.rel_tolerance * std::fabs(ay_);
  return debounce_.update(moving && std::fabs(residual_) > tolerance, dt);
}

}  // namespace tyrefric::estimator::monitors
