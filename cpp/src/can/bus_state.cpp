#include "tyrefric/can/bus_state.hpp"

namespace tyrefric::can {

const char* to_string(BusState state) noexcept {
  switch (state) {
    case BusState::error_active: return "error-active";
    case BusState::error_warning: return "error-warning";
    case BusState::error_passive: return "error-passive";
    case BusState::bus_off: return "bus-off";
  }
  return "unknown";
}

void BusStateModel::set(BusState s, std::int64_t t_ns) noexcept {
  if (s == state_) return;
  state_ = s;
  last_change_ns_ = t_ns;
  ++counters_.state_changes;
}

void BusStateModel::restart(std::int64_t t_ns) noexcept {
  set(BusState::error_active, t_ns);
  counters_known_ = false;
  tx_errors_ = rx_errors_ = 0;
}

bool BusStateModel::on_frame(const Frame& f) noexcept {
  if (f.kind != FrameKind::error) return false;
  const BusState before = state_;
  ++counters_.error_frames;
  const std::uint32_t cls = f.id;
  if (cls & error_class::lost_arbitration) ++counters_.lost_arbitration;
  if (cls & error_class::protocol) ++counters_.protocol_errors;
  if (cls & error_class::no_ack) ++counters_.no_ack;
  if (cls & error_class::counters) {
    counters_known_ = true;
    tx_errors_ = f.data[6];
    rx_errors_ = f.data[7];
  }
  if (cls & error_class::controller) {
    const std::uint8_t st = f.data[1];
    if (st & (controller_status::rx_overflow | controller_status::tx_overflow)) ++counters_.controller_overflows;
    // The most severe condition reported wins; "active" means recovered.
    if (st & (controller_status::rx_passive | controller_status::tx_passive)) {
      set(BusState::error_passive, f.t_ns);
    } else if (st & (controller_status::rx_warning | controller_status::tx_warning)) {
      set(BusState::error_warning, f.t_ns);
    } else if (st & controller_status::active) {
      set(BusState::error_active, f.t_ns);
    }
  }
  if (cls & error_class::bus_off) {
    ++counters_.bus_off_events;
    last_bus_off_ns_ = f.t_ns;
    set(BusState::bus_off, f.t_ns);
  }
  if (cls & error_class::restarted) {
    ++counters_.restarts;
    set(BusState::error_active, f.t_ns);
  }
  return state_ != before;
}

}  // namespace tyrefric::can
