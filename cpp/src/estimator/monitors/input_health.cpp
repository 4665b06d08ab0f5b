#include "tyrefric/estimator/monitors/input_health.hpp"

#include <cmath>

namespace tyrefric::estimator::monitors {

InputHealthMonitor::InputHealthMonitor(const InputHealthConfig& config, const double* max_rates,
                                       std::size_t channel_count) noexcept
    : config_(config), activity_gain_(config.stuck_time_s), count_(channel_count < kMaxChannels ? channel_count : kMaxChannels) {
  for (std::size_t i = 0; i < count_; ++i) channels_[i].max_rate = max_rates[i];
}

void InputHealthMonitor::reset() noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    const double rate = channels_[i].max_rate;
    channels_[i] = Channel{};
    channels_[i].max_rate = rate;
  }
  t_last_ = 0.0;
  since_backwards_ = since_gap_ = 1e300;
  started_ = false;
}

InputHealthStatus InputHealthMonitor::update(double t, const double* values) noexcept {
  InputHealthStatus s;
  if (!config_.enabled || !std::isfinite(t)) return s;
  constexpr double kSlack = 1e-9;

  // Time base. dt is the signal time the stuck clocks advance by (0 when time went backwards).
  double dt = 0.0;
  if (started_) {
    const double step = t - t_last_;
    since_backwards_ += step > 0.0 ? step : 0.0;
    since_gap_ += step > 0.0 ? step : 0.0;
    if (!(step > 0.0)) {
      since_backwards_ = 0.0;
    } else {
      dt = step;
      if (step > config_.max_gap_s + kSlack) since_gap_ = 0.0;
    }
  }
  s.time_backwards = since_backwards_ <= config_.time_fault_hold_s + kSlack;
  s.time_gap = since_gap_ <= config_.time_fault_hold_s + kSlack;
  // Only a time that moved forward becomes the reference (a stamp from the past is not "now").
  if (!started_ || t > t_last_) t_last_ = t;
  started_ = true;

  // Per channel: jumps against the last finite value, and the time without any change. One pass:
  // each channel's verdict needs only its own state and, for "stuck", how many channels are alive.
  const double activity_gain = activity_gain_(dt);
  std::uint32_t unchanged_long = 0, alive = 0;
  std::size_t alive_count = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    Channel& c = channels_[i];
    const double x = values[i];
    c.since_jump += dt;
    if (!std::isfinite(x)) {
      if (c.seen) c.unchanged_time += dt;  // a NaN is not a change
    } else if (!c.seen) {
      c.seen = true;
      c.last = x;
      c.last_t = t;
      c.unchanged_time = 0.0;
    } else {
      const double elapsed = t - c.last_t;
      if (elapsed > 0.0) {
        const double window = elapsed > config_.rate_window_s ? elapsed : config_.rate_window_s;
        if (std::fabs(x - c.last) > c.max_rate * window) c.since_jump = 0.0;
      }
      const bool changed = x != c.last;
      c.unchanged_time = changed ? 0.0 : c.unchanged_time + dt;
      // Share of recent samples that changed (low-pass over stuck_time_s): a live, noisy signal is
      // near 1, a signal that stepped once is not "moving".
      c.activity += ((changed ? 1.0 : 0.0) - c.activity) * activity_gain;
      if (elapsed >= 0.0) {
        c.last = x;
        c.last_t = t;
      }
    }
    if (!c.seen) continue;
    const std::uint32_t b = 1u << i;
    if (c.since_jump <= config_.jump_hold_s + kSlack) s.jump |= b;
    if (c.unchanged_time + kSlack >= config_.stuck_time_s) unchanged_long |= b;
    if (c.activity >= 0.5) alive |= b, ++alive_count;
  }
  // Stuck only relative to another channel that is alive (changing on most samples): a car at
  // rest, or noise-free data that steps now and then, is not a fault. With two or more alive
  // channels every channel has another; with one, every channel but that one.
  const std::uint32_t has_other_alive = alive_count >= 2 ? ~0u : (alive_count == 1 ? ~alive : 0u);
  s.stuck = unchanged_long & has_other_alive;
  return s;
}

}  // namespace tyrefric::estimator::monitors
