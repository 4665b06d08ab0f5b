#pragma once
// Health of the raw input signals, independent of any vehicle model:
//  - stuck: a signal that has not changed at all for `stuck_time_s` while at least one other
//    signal is alive, i.e. changes on most samples (low-passed share of changing samples >= 1/2
//    over `stuck_time_s`): a frozen CAN signal, a dead ADC channel; live sensors carry noise;
//  - jump: a change faster than the signal's largest physical rate (judged over at least
//    `rate_window_s`, so sample-to-sample noise at a high rate is not a jump), held `jump_hold_s`;
//  - time base: a time stamp going backwards or repeating, or a step longer than `max_gap_s`,
//    held `time_fault_hold_s`.
// Non-finite values are neither stuck nor jumping (the estimator flags them out of range); the
// next finite value is compared with the last finite one over the elapsed time. A channel whose
// value has never been finite (an optional wheel speed that is absent) is ignored.
#include <array>
#include <cstddef>
#include <cstdint>

#include "tyrefric/estimator/monitors/low_pass_gain.hpp"
#include "tyrefric/estimator/monitors/monitors_config.hpp"

namespace tyrefric::estimator::monitors {

struct InputHealthStatus {
  std::uint32_t stuck = 0;   // bit i: channel i stuck
  std::uint32_t jump = 0;    // bit i: channel i jumped (within the hold time)
  bool time_backwards = false;  // this or a recent sample's time stamp did not increase
  bool time_gap = false;        // this or a recent step was longer than max_gap_s
  bool time_fault() const noexcept { return time_backwards || time_gap; }
};

class InputHealthMonitor {
 public:
  static constexpr std::size_t kMaxChannels = 16;

  // One max rate per channel [unit/s] (> 0); at most kMaxChannels channels. The rates' units are
  // the channels'; see InputHealthConfig for the estimator's signals.
  InputHealthMonitor(const InputHealthConfig& config, const double* max_rates, std::size_t channel_count) noexcept;

  // t [s]; values: channel_count values.
  InputHealthStatus update(double t, const double* values) noexcept;
  std::size_t channel_count() const noexcept { return count_; }
  void reset() noexcept;

 private:
  struct Channel {
    double max_rate = 0.0;
    double last = 0.0;            // last finite value
    double last_t = 0.0;          // its time
    double unchanged_time = 0.0;  // time since the value last changed [s]
    double since_jump = 1e300;
    double activity = 0.0;        // low-passed share of samples that changed [-]
    bool seen = false;
  };
  InputHealthConfig config_;
  LowPassGain activity_gain_;
  std::array<Channel, kMaxChannels> channels_{};
  std::size_t count_;
  double t_last_ = 0.0, since_backwards_ = 1e300, since_gap_ = 1e300;
  bool started_ = false;
};

}  // namespace tyrefric::estimator::monitors
