#pragma once
// One CAN frame as it travels through tyrefric: classic CAN 2.0 or CAN FD, with the
// semantics of Linux' can_frame / canfd_frame (11/29-bit ids, RTR, error frames,
// FD flags), plus where and when it was seen: an integer nanosecond time stamp,
// the clock that produced it and the index of the bus it came from.
// It is not a kernel struct (no flag bits folded into the id) and never carries
// float seconds: time is int64 ns from the clock's epoch.
#include <array>
#include <cstdint>

namespace tyrefric::can {

// Which clock produced Frame::t_ns (numbering is stable, it crosses into Python).
enum class ClockDomain : std::uint8_t {
  none = 0,             // no time stamp available
  kernel_software = 1,  // SO_TIMESTAMPING software receive stamp (CLOCK_REALTIME)
  hardware = 2,         // controller's hardware stamp (raw or system-converted)
  file = 3,             // read from a log file
  monotonic = 4,        // CLOCK_MONOTONIC stamp taken by tyrefric itself (TimestampMode::none)
  realtime = 5,         // CLOCK_REALTIME stamp taken by tyrefric: a frame the kernel did not
                        // stamp, in the epoch of kernel_software stamps and the ECU's grid
};

// What a frame is.
enum class FrameKind : std::uint8_t {
  data = 0,    // classic or FD data frame
  remote = 1,  // classic RTR frame (carries a requested length, no data)
  error = 2,   // SocketCAN error frame (id = error class bits, 8 data bytes)
};

// CAN FD flag bits (linux/can.h CANFD_*).
inline constexpr std::uint8_t kFdBitRateSwitch = 0x01;  // BRS
inline constexpr std::uint8_t kFdErrorStateIndicator = 0x02;  // ESI
inline constexpr std::uint8_t kFdFormat = 0x04;  // FDF (set by newer kernels on FD frames)

inline constexpr std::uint32_t kStandardIdMask = 0x7FFu;
inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFu;
inline constexpr std::uint8_t kClassicMaxLength = 8;
inline constexpr std::uint8_t kFdMaxLength = 64;

struct Frame {
  std::int64_t t_ns = 0;                         // time stamp [ns] in `clock`'s epoch
  std::uint32_t id = 0;                          // 11- or 29-bit id; error class for error frames
  FrameKind kind = FrameKind::data;
  bool extended = false;                         // 29-bit id
  bool fd = false;                               // CAN FD frame
  std::uint8_t fd_flags = 0;                     // BRS/ESI/FDF bits (FD only), kept as read
  std::uint8_t length = 0;                       // payload bytes (RTR: requested length)
  std::uint8_t raw_dlc = 0;                      // classic only: DLC 9..15 when length == 8, else 0
  std::uint8_t bus = 0;                          // index of the bus/interface it came from
  bool local = false;                            // sent by this host (SocketCAN MSG_DONTROUTE), e.g. our own SYNC
  ClockDomain clock = ClockDomain::none;
  std::array<std::uint8_t, kFdMaxLength> data{};  // bytes beyond `length` are zero
};

// Valid CAN FD payload lengths are 0..8, 12, 16, 20, 24, 32, 48, 64.
constexpr bool is_valid_fd_length(unsigned length) noexcept {
  return length <= 8 || length == 12 || length == 16 || length == 20 || length == 24 || length == 32 ||
         length == 48 || length == 64;
}

// DLC code (0..15) for a valid FD length.
constexpr std::uint8_t fd_length_to_dlc(unsigned length) noexcept {
  if (length <= 8) return static_cast<std::uint8_t>(length);
  if (length <= 12) return 9;
  if (length <= 16) return 10;
  if (length <= 20) return 11;
  if (length <= 24) return 12;
  if (length <= 32) return 13;
  if (length <= 48) return 14;
  return 15;
}

}  // namespace tyrefric::can
