#pragma once
// Where frames come from, seen by the consumer: a live SocketCAN reader, a candump log,
// or a test double. poll() is the real-time call: noexcept, no allocation, it fills a
// caller-owned array and reports through a status and per-bus health counters.
#include <cstddef>
#include <cstdint>

#include "tyrefric/can/bus_state.hpp"
#include "tyrefric/can/frame.hpp"

namespace tyrefric::can {

// Numbering is stable.
enum class PollStatus : std::uint8_t {
  frames = 0,       // at least one frame returned
  timeout = 1,      // nothing within the timeout
  end_of_data = 2,  // a finite source (log) is exhausted
  degraded = 3,     // frames or not, some bus is down/gone (see BusHealth)
  failed = 4,       // the source cannot deliver any more (e.g. epoll error)
};

enum class LinkState : std::uint8_t {
  up = 0,
  down = 1,   // ENETDOWN: interface exists but is down
  gone = 2,   // ENODEV: interface removed; rebinding is attempted
};

struct BusHealth {
  LinkState link = LinkState::up;
  std::uint64_t frames = 0;          // data + remote frames delivered
  std::uint64_t error_frames = 0;
  std::uint64_t kernel_drops = 0;    // SO_RXQ_OVFL (socket queue overflow), or DROPCOUNT in logs
  std::uint64_t malformed = 0;       // datagrams of an unexpected size, log lines that did not parse
  std::uint64_t link_losses = 0;     // times the link went down or away
  std::uint64_t rebinds = 0;         // successful re-opens after a loss
  std::uint64_t estimated_stamps = 0;  // hardware-stamped bus, frame without a hardware stamp (BusClock)
  int last_errno = 0;
  std::int64_t last_frame_ns = 0;    // stamp of the last frame (its own clock)
  BusStateModel bus_state;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Up to `capacity` frames, waiting at most timeout_ms (0 = do not wait, -1 = forever).
  virtual std::size_t poll(Frame* frames, std::size_t capacity, int timeout_ms, PollStatus& status) noexcept = 0;
  virtual std::size_t bus_count() const noexcept = 0;
  virtual const BusHealth& health(std::size_t bus) const noexcept = 0;
};

}  // namespace tyrefric::can
