#pragma once
// The ECU's data path in one object: CAN frames → DBC decoding and signal supervision
// (tyrefric::can) → one estimator::SensorSample per tick of a fixed grid at the configured
// estimator rate ([can.estimator] rate_hz) → FrictionEstimator. Frames are fed in arrival
// order; before a frame is taken, every tick strictly before its time stamp runs, so a tick
// at time t sees exactly the frames stamped <= t. Construction validates and allocates;
// push()/advance_to() are noexcept and allocate nothing (sinks must not throw either).
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "tyrefric/can/frame.hpp"
#include "tyrefric/can/signal_supervisor.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"
#include "tyrefric/pipeline/config.hpp"

namespace tyrefric::pipeline {

// The one mapping from the supervisor's sample to the estimator's input: channel i is input
// signal i (the same bit of the stale mask), t = t_ns·1e-9, age_s[i] = age_ns[i]·1e-9 (never
// received: age_ns = INT64_MAX, ~9.2e9 s). An optional input no mapping feeds is NaN (not
// available), a required one 0 (and the estimator's own checks flag it).
estimator::SensorSample to_sensor_sample(const can::SupervisedSample& supervised) noexcept;

struct PipelineCounters {
  std::uint64_t frames = 0;             // frames pushed
  std::uint64_t unknown_bus_frames = 0; // frame.bus outside the configured buses (not taken)
  std::uint64_t late_frames = 0;        // stamped before the last tick run (taken, no tick rewound)
  std::uint64_t time_jumps = 0;         // forward gaps > max_gap: the grid was re-anchored
  std::uint64_t estimates = 0;          // estimator steps
  std::uint64_t stale_samples = 0;      // ticks with any input stale
  std::uint64_t stale_periods = 0;      // onsets: the stale mask went from clean to non-zero
  std::array<std::uint64_t, estimator::kSignalCount> stale_onsets{};  // per input
  std::vector<std::uint64_t> frames_per_bus;                    // sized at construction
  std::vector<std::uint64_t> drops_per_bus;                     // kernel drops reported per bus
};

// What a sink receives per tick (references valid during the call).
struct Estimate {
  const can::SupervisedSample& supervised;
  const estimator::SensorSample& input;
  const estimator::FrictionState& state;
};

class CanEstimatorPipeline {
 public:
  // Throws std::invalid_argument if the configuration has no [can] section.
  explicit CanEstimatorPipeline(const PipelineConfig& config);

  // Runs the ticks before frame.t_ns (calling on_estimate for each), then feeds the frame.
  template <class Sink>
  void push(const can::Frame& frame, Sink&& on_estimate) noexcept {
    run_ticks_before(frame.t_ns, on_estimate);
    take(frame);
  }
  // Runs every tick at or before now_ns (live: the clock; end of a log: its last stamp).
  template <class Sink>
  void advance_to(std::int64_t now_ns, Sink&& on_estimate) noexcept {
    if (now_ns == std::numeric_limits<std::int64_t>::max()) return;
    run_ticks_before(now_ns + 1, on_estimate);
  }
  // Frames lost on a bus (SO_RXQ_OVFL delta, DROPCOUNT line).
  void on_kernel_drops(std::size_t bus, std::uint64_t dropped, std::int64_t now_ns) noexcept;
  // The live reader's link state of a bus (see SignalSupervisor::on_link).
  void on_link(std::size_t bus, can::LinkState link, std::int64_t now_ns) noexcept { supervisor_.on_link(bus, link, now_ns); }

  can::SignalSupervisor& supervisor() noexcept { return supervisor_; }
  const can::SignalSupervisor& supervisor() const noexcept { return supervisor_; }
  const estimator::FrictionEstimator& estimator() const noexcept { return estimator_; }
  const PipelineCounters& counters() const noexcept { return counters_; }
  std::int64_t period_ns() const noexcept { return period_ns_; }
  std::size_t bus_count() const noexcept { return counters_.frames_per_bus.size(); }
  // Bus-state changes seen on bus b (error frames through the supervisor's model).
  std::uint64_t bus_state_changes(std::size_t bus) const noexcept;

  // A forward gap longer than this re-anchors the grid instead of stepping through it
  // (a clock jump in a log must not run billions of ticks).
  static constexpr std::int64_t kMaxGapNs = 10'000'000'000;

 private:
  template <class Sink>
  void run_ticks_before(std::int64_t t_ns, Sink& on_estimate) noexcept {
    if (!started_) return;
    if (t_ns - next_tick_ns_ > kMaxGapNs) {
      ++counters_.time_jumps;
      next_tick_ns_ = align_up(t_ns - kMaxGapNs);
    }
    while (next_tick_ns_ < t_ns) {
      tick(next_tick_ns_);
      on_estimate(Estimate{supervised_, input_, state_});
      next_tick_ns_ += period_ns_;
    }
  }
  void take(const can::Frame& frame) noexcept;
  void tick(std::int64_t t_ns) noexcept;
  std::int64_t align_up(std::int64_t t_ns) const noexcept;

  can::SignalSupervisor supervisor_;
  estimator::FrictionEstimator estimator_;
  std::int64_t period_ns_ = 0;
  std::int64_t next_tick_ns_ = 0;
  bool started_ = false;
  std::uint32_t previous_stale_ = 0;
  can::SupervisedSample supervised_;
  estimator::SensorSample input_;
  estimator::FrictionState state_;
  PipelineCounters counters_;
};

}  // namespace tyrefric::pipeline
