#pragma once
// Causal yaw-acceleration estimate (docs/method.md 2): the yaw-rate signal is low-passed by two
// cascaded first-order sections (a critically damped second-order low-pass, -3 dB at the
// configured cut-off), then differentiated by a backward difference of the filter output,
// which is exact for a ramp (unity DC gain). Each section's gain uses the actual sample
// interval, so uneven sampling is handled.
// Not a zero-phase filter: offline tools may do better.

namespace tyrefric::vehicle {

class YawAccelerationFilter {
 public:
  // cutoff [Hz] > 0; a gap longer than max_gap [s] (or a non-increasing time stamp) restarts
  // the filter at the current yaw rate. Throws std::invalid_argument for bad values.
  YawAccelerationFilter(double cutoff_hz, double max_gap_s);

  // Feeds one sample (time [s], yaw rate [rad/s]) and returns r_dot [rad/s^2]. Non-finite
  // inputs leave the state unchanged and return the last estimate.
  double update(double t, double yaw_rate) noexcept;
  double value() const noexcept { return rate_; }
  // True until two consecutive samples have been filtered since the last (re)start.
  bool warming_up() const noexcept { return samples_ < 2; }
  void reset() noexcept;

  double section_time_constant() const noexcept { return tau_; }

 private:
  double tau_;
  double max_gap_;
  double y1_ = 0.0, y2_ = 0.0, t_last_ = 0.0, rate_ = 0.0;
  int samples_ = 0;
};

}  // namespace tyrefric::vehicle
