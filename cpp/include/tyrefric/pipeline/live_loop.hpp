#pragma once
// The live loop, written once for every caller (tyrefric-ecu --can, the tests): one poll of
// a FrameSource (SocketCanReader, or its socketpair seam) into a CanEstimatorPipeline, with
// the source's per-bus health passed on (kernel-drop deltas, link state changes), the ticks
// up to now, and the CANopen master's frames (NMT, SYNC) handed to a sender. Frames go in
// as read, Frame::local included (the supervisor tells our own frames from others').
// Construction allocates; step() is noexcept and allocation-free (as sink and send must be).
#include <cstdint>
#include <string>
#include <vector>

#include "tyrefric/can/frame_source.hpp"
#include "tyrefric/can/socketcan_reader.hpp"
#include "tyrefric/pipeline/can_estimator.hpp"

namespace tyrefric::pipeline {

// The reader's options for the configured buses, bus i on interfaces[i]: the kernel filters
// the supervisor needs, each bus' `fd` key ([can.buses.<name>] fd, so CAN FD frames arrive
// live as they replay), and software stamps (CLOCK_REALTIME, the clock the ticks run on;
// hardware stamps may be a raw controller clock). Throws std::invalid_argument unless there
// is one interface per configured bus.
can::SocketCanOptions live_options(const CanEstimatorPipeline& pipe, std::vector<std::string> interfaces);

class LiveLoop {
 public:
  static constexpr std::size_t kBatch = 64;

  // `source` has one bus per configured bus, in the configuration's order.
  LiveLoop(can::FrameSource& source, CanEstimatorPipeline& pipe)
      : source_(source), pipe_(pipe), drops_(source.bus_count(), 0), link_(source.bus_count(), can::LinkState::up) {}

  // One poll (waiting at most timeout_ms), then: every frame into the pipeline, kernel
  // drops and link changes of each bus at `now()` (taken after the poll, on the clock the
  // frames are stamped in), the ticks up to it, and the master's due frames to send(frame).
  template <class Now, class Sink, class Send>
  can::PollStatus step(int timeout_ms, Now&& now, Sink&& sink, Send&& send) noexcept {
    can::PollStatus status{};
    const std::size_t n = source_.poll(frames_, kBatch, timeout_ms, status);
    for (std::size_t i = 0; i < n; ++i) pipe_.push(frames_[i], sink);
    const std::int64_t t = now();
    for (std::size_t b = 0; b < drops_.size(); ++b) {
      const can::BusHealth& h = source_.health(b);
      if (h.kernel_drops != drops_[b]) pipe_.on_kernel_drops(b, h.kernel_drops - drops_[b], t);
      drops_[b] = h.kernel_drops;
      if (h.link != link_[b]) pipe_.on_link(b, h.link, t);
      link_[b] = h.link;
    }
    pipe_.advance_to(t, sink);
    const std::size_t m = pipe_.supervisor().tick(t, master_, kMasterFrames);
    for (std::size_t i = 0; i < m; ++i) send(master_[i]);
    return status;
  }

 private:
  static constexpr std::size_t kMasterFrames = 8;
  can::FrameSource& source_;
  CanEstimatorPipeline& pipe_;
  std::vector<std::uint64_t> drops_;
  std::vector<can::LinkState> link_;
  can::Frame frames_[kBatch];
  can::Frame master_[kMasterFrames];
};

}  // namespace tyrefric::pipeline
