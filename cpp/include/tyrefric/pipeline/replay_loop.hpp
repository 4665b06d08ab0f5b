#pragma once
// The replay loop, written once for every caller (tyrefric-ecu --replay, tyrefric.replay in
// Python, the tests): every item of a CandumpReplay into a CanEstimatorPipeline, kernel drops
// at the last frame's time, and the ticks up to the last stamp at the end. noexcept and
// allocation-free as its parts are.
#include <cstdint>

#include "tyrefric/pipeline/can_estimator.hpp"
#include "tyrefric/pipeline/candump_replay.hpp"

namespace tyrefric::pipeline {

// Does nothing before a frame; the ECU's --realtime passes a pacer that waits instead.
struct NoPacing {
  bool operator()(const can::Frame&) const noexcept { return true; }
};

// `pace(frame)` runs before each frame is pushed and returns false to stop (an interrupt):
// the loop then ends without the final ticks. Returns false if stopped, true at the end.
template <class Sink, class Pace = NoPacing>
bool run_replay(CandumpReplay& replay, CanEstimatorPipeline& pipe, Sink&& sink, Pace&& pace = Pace{}) noexcept {
  can::Frame frame;
  std::size_t drop_bus = 0;
  std::uint64_t dropped = 0;
  std::int64_t last_ns = 0;
  bool any = false;
  for (;;) {
    const ReplayItem item = replay.next(frame, drop_bus, dropped);
    if (item == ReplayItem::end) break;
    if (item == ReplayItem::drops) {
      pipe.on_kernel_drops(drop_bus, dropped, last_ns);
      continue;
    }
    if (!pace(frame)) return false;
    if (!any || frame.t_ns > last_ns) last_ns = frame.t_ns;
    any = true;
    pipe.push(frame, sink);
  }
  if (any) pipe.advance_to(last_ns, sink);
  return true;
}

}  // namespace tyrefric::pipeline
