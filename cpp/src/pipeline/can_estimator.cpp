#include "tyrefric/pipeline/can_estimator.hpp"

#include <cmath>
#include <stdexcept>

#include "tyrefric/estimator/columns.hpp"

namespace tyrefric::pipeline {
namespace {

static_assert(estimator::kSignalCount <= can::kMaxChannels, "every estimator input needs a supervisor channel");

const can::CanConfig& require_can(const PipelineConfig& config) {
  if (!config.can) {
    throw std::invalid_argument("can: the configuration " + config.source +
                                " has no [can] section (which bus, message and signal feeds each input)");
  }
  return *config.can;
}

}  // namespace

estimator::SensorSample to_sensor_sample(const can::SupervisedSample& s) noexcept {
  estimator::SensorSample out;
  for (const auto& in : estimator::kInputSignals) {
    const std::size_t i = channel(in.signal);
    if (in.signal == estimator::Signal::t) {
      out.t = static_cast<double>(s.t_ns) * 1e-9;
    } else if ((s.mapped >> i) & 1u) {
      out.*in.member = s.value[i];
    } else if (in.presence == estimator::Presence::required) {
      out.*in.member = 0.0;
    }  // else: the optional input's default, NaN = not available
    out.age_s[i] = static_cast<double>(s.age_ns[i]) * 1e-9;
  }
  out.stale_signals = s.stale_signals;
  return out;
}

CanEstimatorPipeline::CanEstimatorPipeline(const PipelineConfig& config)
    : supervisor_(require_can(config)), estimator_(config) {
  const double rate = config.can->estimator_rate_hz;
  if (!(rate >= 1.0 && rate <= 10000.0)) {
    throw ConfigError("can.estimator.rate_hz", "expected 1..10000 Hz, got " + std::to_string(rate));
  }
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / rate));
  counters_.frames_per_bus.assign(config.can->buses.size(), 0);
  counters_.drops_per_bus.assign(config.can->buses.size(), 0);
}

std::int64_t CanEstimatorPipeline::align_up(std::int64_t t_ns) const noexcept {
  // First grid point >= t_ns on multiples of the period (floor division for negatives).
  std::int64_t q = t_ns / period_ns_;
  if (q * period_ns_ < t_ns) ++q;
  return q * period_ns_;
}

void CanEstimatorPipeline::take(const can::Frame& frame) noexcept {
  ++counters_.frames;
  if (frame.bus >= counters_.frames_per_bus.size()) {
    ++counters_.unknown_bus_frames;
    return;
  }
  ++counters_.frames_per_bus[frame.bus];
  if (!started_) {
    started_ = true;
    next_tick_ns_ = align_up(frame.t_ns);
  } else if (frame.t_ns < next_tick_ns_ - period_ns_) {
    ++counters_.late_frames;
  }
  supervisor_.on_frame(frame);
}

void CanEstimatorPipeline::on_kernel_drops(std::size_t bus, std::uint64_t dropped, std::int64_t now_ns) noexcept {
  if (bus < counters_.drops_per_bus.size()) counters_.drops_per_bus[bus] += dropped;
  supervisor_.on_kernel_drops(bus, dropped, now_ns);
}

void CanEstimatorPipeline::tick(std::int64_t t_ns) noexcept {
  supervised_ = supervisor_.sample(t_ns);
  input_ = to_sensor_sample(supervised_);
  state_ = estimator_.step(input_);
  ++counters_.estimates;
  const std::uint32_t stale = supervised_.stale_signals;
  if (stale != 0) ++counters_.stale_samples;
  if (stale != 0 && previous_stale_ == 0) ++counters_.stale_periods;
  const std::uint32_t onsets = stale & ~previous_stale_;
  for (std::size_t i = 0; i < estimator::kSignalCount; ++i) {
    if (onsets & (1u << i)) ++counters_.stale_onsets[i];
  }
  previous_stale_ = stale;
}

std::uint64_t CanEstimatorPipeline::bus_state_changes(std::size_t bus) const noexcept {
  return supervisor_.bus_state(bus).counters().state_changes;
}

}  // namespace tyrefric::pipeline
