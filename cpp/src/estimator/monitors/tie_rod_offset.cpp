#include "tyrefric/estimator/monitors/tie_rod_offset.hpp"

#include <cmath>

namespace tyrefric::estimator::monitors {

TieRodOffsetMonitor::TieRodOffsetMonitor(const TieRodOffsetConfig& config) noexcept
    : config_(config),
      residual_gain_(config.residual_time_constant_s),
      tracking_gain_(config.tracking_time_constant_s),
      residual_debounce_(config.residual_persistence_s, config.clear_s) {}

void TieRodOffsetMonitor::invalidate() noexcept {
  offset_ = 0.0;
  residual_ = 0.0;
  straight_time_ = 0.0;
  residual_debounce_.reset();
}

void TieRodOffsetMonitor::reset() noexcept {
  invalidate();
  status_ = TieRodOffsetStatus{};
}

TieRodOffsetStatus TieRodOffsetMonitor::update(double dt, double force, double vx, double ay, double yaw_rate,
                                               double steering_wheel_angle) noexcept {
  if (!(dt >= 0.0)) dt = 0.0;
  TieRodOffsetStatus s;
  const bool finite = std::isfinite(force) && std::isfinite(vx) && std::isfinite(ay) && std::isfinite(yaw_rate) &&
                      std::isfinite(steering_wheel_angle);
  s.straight = config_.enabled && finite && vx >= config_.min_speed &&
               std::fabs(ay) < config_.straight_max_lateral_acceleration &&
               std::fabs(yaw_rate) < config_.straight_max_yaw_rate &&
               std::fabs(steering_wheel_angle) < config_.straight_max_steering_wheel_angle;
  if (s.straight) {
    // Fast residual first (against the offset before this sample), then the slow tracker. The
    // tracker averages all straight samples until it has seen one time constant of them, so the
    // first estimate is not biased towards the initial zero.
    const double residual = force - offset_;
    residual_ += (residual - residual_) * residual_gain_(dt);
    straight_time_ += dt;
    double gain = tracking_gain_(dt);
    if (straight_time_ > 0.0 && straight_time_ < config_.tracking_time_constant_s) gain = std::fmax(gain, dt / straight_time_);
    if (straight_time_ == 0.0) gain = 1.0;  // the very first straight sample
    offset_ += gain * (force - offset_);
    residual_debounce_.update(std::fabs(residual_) > config_.flag_threshold, dt);
  }
  s.offset = offset_;
  s.offset_known = straight_time_ + 1e-9 >= config_.min_straight_time_s;
  const bool within = std::fabs(offset_) <= config_.compensation_limit;
  s.compensated = config_.enabled && s.offset_known && within && std::fabs(offset_) > config_.flag_threshold;
  s.drift = config_.enabled && (residual_debounce_.active() || (s.offset_known && !within));
  s.compensated_force = (config_.enabled && s.offset_known && within && std::isfinite(force)) ? force - offset_ : force;
  status_ = s;
  return s;
}

}  // namespace tyrefric::estimator::monitors
