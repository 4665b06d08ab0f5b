#pragma once
// The fault-confinement state of one CAN bus as seen from SocketCAN error frames
// (linux/can/error.h): error-active, error-warning, error-passive, bus-off, with the
// restarts after bus-off and the controller's error counters when the kernel reports
// them. It is fed with error frames from a live socket or a log; it does not talk to the
// controller (restarting is the kernel's job: `ip link set canX type can restart-ms N`).
#include <cstdint>

#include "tyrefric/can/frame.hpp"

namespace tyrefric::can {

// Numbering is stable (crosses into Python).
enum class BusState : std::uint8_t {
  error_active = 0,
  error_warning = 1,   // an error counter >= 96
  error_passive = 2,   // an error counter >= 128
  bus_off = 3,         // transmit error counter > 255: the controller left the bus
};

const char* to_string(BusState state) noexcept;

// Error classes (CAN_ERR_* in the error frame's id).
namespace error_class {
inline constexpr std::uint32_t tx_timeout = 0x001;
inline constexpr std::uint32_t lost_arbitration = 0x002;
inline constexpr std::uint32_t controller = 0x004;
inline constexpr std::uint32_t protocol = 0x008;
inline constexpr std::uint32_t transceiver = 0x010;
inline constexpr std::uint32_t no_ack = 0x020;
inline constexpr std::uint32_t bus_off = 0x040;
inline constexpr std::uint32_t bus_error = 0x080;
inline constexpr std::uint32_t restarted = 0x100;
inline constexpr std::uint32_t counters = 0x200;  // data[6] = tx, data[7] = rx error counter
}  // namespace error_class

// Controller status bits (data[1] of a CAN_ERR_CRTL frame).
namespace controller_status {
inline constexpr std::uint8_t rx_overflow = 0x01;
inline constexpr std::uint8_t tx_overflow = 0x02;
inline constexpr std::uint8_t rx_warning = 0x04;
inline constexpr std::uint8_t tx_warning = 0x08;
inline constexpr std::uint8_t rx_passive = 0x10;
inline constexpr std::uint8_t tx_passive = 0x20;
inline constexpr std::uint8_t active = 0x40;
}  // namespace controller_status

struct BusStateCounters {
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off_events = 0;
  std::uint64_t restarts = 0;
  std::uint64_t state_changes = 0;
  std::uint64_t protocol_errors = 0;
  std::uint64_t no_ack = 0;
  std::uint64_t lost_arbitration = 0;
  std::uint64_t controller_overflows = 0;
};

class BusStateModel {
 public:
  // Applies one error frame (other frames are ignored). Returns true if the state changed.
  bool on_frame(const Frame& frame) noexcept;
  // The controller was restarted outside the error-frame protocol (ip link set down/up,
  // a re-created interface: Linux sends CAN_ERR_RESTARTED only for restart-ms or an
  // explicit restart): back to error-active, error counters unknown. The last bus-off
  // time is kept so hold-off windows after it still apply.
  void restart(std::int64_t t_ns) noexcept;

  BusState state() const noexcept { return state_; }
  std::int64_t last_change_ns() const noexcept { return last_change_ns_; }
  std::int64_t last_bus_off_ns() const noexcept { return last_bus_off_ns_; }
  bool counters_known() const noexcept { return counters_known_; }
  std::uint8_t tx_error_counter() const noexcept { return tx_errors_; }
  std::uint8_t rx_error_counter() const noexcept { return rx_errors_; }
  const BusStateCounters& counters() const noexcept { return counters_; }

 private:
  void set(BusState s, std::int64_t t_ns) noexcept;

  BusState state_ = BusState::error_active;
  std::int64_t last_change_ns_ = 0;
  std::int64_t last_bus_off_ns_ = INT64_MIN;
  bool counters_known_ = false;
  std::uint8_t tx_errors_ = 0;
  std::uint8_t rx_errors_ = 0;
  BusStateCounters counters_;
};

}  // namespace tyrefric::can
