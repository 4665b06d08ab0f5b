#pragma once
// Live frames from Linux SocketCAN raw sockets: one or more interfaces in one epoll loop,
// recvmmsg batches, kernel receive filters for the ids the configuration needs, error
// frames on (decoded into each bus' BusStateModel), SO_TIMESTAMPING (hardware stamp when
// the driver gives one, else the kernel's software stamp), SO_RXQ_OVFL drop counters,
// optional CAN FD, a receive buffer sized with SO_RCVBUFFORCE (falling back to
// SO_RCVBUF). An interface that goes down (ENETDOWN) or away (ENODEV) is reported in its
// BusHealth and re-opened when it comes back.
//
// Construction validates and opens everything and throws SocketCanError with a distinct
// kind for: kernel without PF_CAN (EAFNOSUPPORT), interface missing, interface down,
// permission denied. poll() is noexcept and allocation-free.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "tyrefric/can/frame_source.hpp"

struct msghdr;

namespace tyrefric::can {

enum class SocketCanErrorKind : std::uint8_t {
  no_pf_can = 0,          // socket(PF_CAN) failed with EAFNOSUPPORT: kernel without CAN support
  interface_missing = 1,  // no such interface (ENODEV)
  interface_down = 2,     // interface exists but is not up (ENETDOWN / !IFF_UP)
  permission_denied = 3,  // EPERM / EACCES
  invalid_option = 4,     // bad options (empty list, name too long, ...)
  system = 5,             // any other failing system call
};

const char* to_string(SocketCanErrorKind kind) noexcept;

// The kind a failing socket/ioctl/bind errno maps to (EAFNOSUPPORT, ENODEV, ENETDOWN,
// EPERM/EACCES; anything else is `system`).
SocketCanErrorKind classify_errno(int error_number) noexcept;

class SocketCanError : public std::runtime_error {
 public:
  SocketCanError(SocketCanErrorKind kind, std::string interface, int error_number, const std::string& message);
  SocketCanErrorKind kind() const noexcept { return kind_; }
  const std::string& interface() const noexcept { return interface_; }
  int error_number() const noexcept { return errno_; }

 private:
  SocketCanErrorKind kind_;
  std::string interface_;
  int errno_;
};

struct IdFilter {
  std::uint32_t id = 0;
  bool extended = false;
};

enum class TimestampMode : std::uint8_t {
  prefer_hardware = 0,  // SO_TIMESTAMPING with hardware and software sources
  software = 1,         // SO_TIMESTAMPING software receive stamps only
  none = 2,             // no kernel stamps: CLOCK_MONOTONIC at receipt
};

struct SocketCanOptions {
  std::vector<std::string> interfaces;           // bus i = interfaces[i]
  std::vector<std::vector<IdFilter>> filters;    // per interface; empty (or missing) = all ids
  std::vector<bool> fd;                          // per interface: accept CAN FD frames (CAN_RAW_FD_FRAMES); missing = no
  bool error_frames = true;                      // CAN_RAW_ERR_FILTER = all error classes
  int receive_buffer_bytes = 1 << 20;            // SO_RCVBUFFORCE, else SO_RCVBUF
  TimestampMode timestamps = TimestampMode::prefer_hardware;
  unsigned batch = 64;                           // datagrams per recvmmsg (1..1024)
  int rebind_interval_ms = 500;                  // how often a lost interface is retried
};

// Per-datagram metadata from the control messages.
struct ReceiveMeta {
  bool has_software_stamp = false;
  bool has_hardware_stamp = false;
  std::int64_t software_ns = 0;   // CLOCK_REALTIME
  std::int64_t hardware_ns = 0;   // raw hardware clock
  bool has_drop_counter = false;
  std::uint32_t drop_counter = 0;  // SO_RXQ_OVFL: cumulative drops of this socket
};

// Parses the control messages of one received datagram (SCM_TIMESTAMPING,
// SO_TIMESTAMPNS, SO_TIMESTAMP, SO_RXQ_OVFL); unknown ones are ignored. noexcept.
ReceiveMeta parse_control_messages(const msghdr& message) noexcept;

// Converts one datagram of a CAN_RAW socket (struct can_frame, 16 bytes, or struct
// canfd_frame, 72 bytes) into a Frame. False for any other size or an invalid length.
bool frame_from_datagram(const void* bytes, std::size_t size, Frame& frame) noexcept;

// One bus' time stamps, in one clock for the whole run (docs/can.md "Time stamps"):
// - none: CLOCK_MONOTONIC at receipt, always;
// - software: the kernel's software stamp, else CLOCK_REALTIME now (the same clock);
// - prefer_hardware: the bus' first frame decides. With a hardware stamp the bus is a
//   hardware bus: a later frame without one gets its software stamp (else CLOCK_REALTIME
//   now) moved by the hardware − software offset of the last frame that had both, keeps
//   ClockDomain::hardware and counts as estimated. Without one it is a software bus for
//   the rest of the run: hardware stamps that appear later are ignored.
class BusClock {
 public:
  explicit BusClock(TimestampMode mode = TimestampMode::prefer_hardware) noexcept : mode_(mode) {}
  // Stamps `frame` (t_ns, clock); true if the stamp is an estimate (see above). noexcept.
  bool stamp(const ReceiveMeta& meta, Frame& frame) noexcept;
  // The bus' clock: none before its first frame under prefer_hardware.
  ClockDomain domain() const noexcept { return domain_; }

 private:
  TimestampMode mode_;
  ClockDomain domain_ = ClockDomain::none;
  std::int64_t hardware_minus_software_ns_ = 0;
};

// Orders frames[0..n) by t_ns, keeping the order of equal stamps (a poll() batch drains one
// bus after another; this merges them). Insertion sort: noexcept, no allocation, linear on
// the already sorted per-bus runs it is given.
void sort_by_time(Frame* frames, std::size_t n) noexcept;

class SocketCanReader final : public FrameSource {
 public:
  explicit SocketCanReader(SocketCanOptions options);
  ~SocketCanReader() override;
  SocketCanReader(const SocketCanReader&) = delete;
  SocketCanReader& operator=(const SocketCanReader&) = delete;

  // Test/integration seam: the same receive loop over already-open datagram sockets
  // (e.g. socketpair(AF_UNIX, SOCK_SEQPACKET) carrying raw frame structs). The reader
  // takes ownership; nothing is configured on them and they are never rebound. As the kernel
  // does without CAN_RAW_FD_FRAMES, a CAN FD datagram on a bus without `fd` is not delivered.
  static std::unique_ptr<SocketCanReader> adopt(std::vector<int> sockets, SocketCanOptions options);

  std::size_t poll(Frame* frames, std::size_t capacity, int timeout_ms, PollStatus& status) noexcept override;
  std::size_t bus_count() const noexcept override { return buses_.size(); }
  const BusHealth& health(std::size_t bus) const noexcept override { return buses_[bus].health; }

  // Effective receive buffer of bus i and whether SO_RCVBUFFORCE was allowed.
  int receive_buffer_bytes(std::size_t bus) const noexcept { return buses_[bus].rcvbuf; }
  bool receive_buffer_forced(std::size_t bus) const noexcept { return buses_[bus].rcvbuf_forced; }

 private:
  struct Bus {
    std::string name;
    int fd = -1;
    unsigned ifindex = 0;
    BusHealth health;
    std::uint32_t last_drop_counter = 0;
    bool adopted = false;
    int rcvbuf = 0;
    bool rcvbuf_forced = false;
    std::int64_t next_rebind_ns = 0;
    BusClock clock;  // kept across rebinds: one clock per bus for the reader's lifetime
  };
  struct Buffers;

  SocketCanReader(SocketCanOptions options, bool adopted);
  void open_bus(std::size_t index);               // throws SocketCanError
  bool try_reopen(std::size_t index) noexcept;    // after a loss
  void lose(std::size_t index, int error_number) noexcept;
  std::size_t drain(std::size_t index, Frame* frames, std::size_t capacity) noexcept;
  bool fd_frames(std::size_t index) const noexcept { return index < options_.fd.size() && options_.fd[index]; }

  SocketCanOptions options_;
  std::vector<Bus> buses_;
  int epoll_fd_ = -1;
  Buffers* buffers_ = nullptr;
};

}  // namespace tyrefric::can
