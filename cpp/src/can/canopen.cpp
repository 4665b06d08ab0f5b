#include "tyrefric/can/canopen.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tyrefric::can {

Frame make_nmt_command(NmtCommand command, std::uint8_t node_id) noexcept {
  Frame f;
  f.id = canopen::kNmtId;
  f.length = 2;
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node_id;
  return f;
}

Frame make_sync() noexcept {
  Frame f;
  f.id = canopen::kSyncId;
  f.length = 0;
  return f;
}

bool decode_analog_inputs(const Frame& frame, std::array<AnalogInput, 4>& inputs, unsigned count) noexcept {
  if (count > 4 || frame.length < 2 * count) return false;
  for (unsigned k = 0; k < count; ++k) {
    const auto raw = static_cast<std::int16_t>(static_cast<std::uint16_t>(frame.data[2 * k] | (frame.data[2 * k + 1] << 8)));
    inputs[k].raw = raw;
    inputs[k].volts = raw * (10.0 / 32768.0);  // KL3132: 16-bit signed over ±10 V
    inputs[k].saturated = raw == canopen::kSaturatedLow || raw == canopen::kSaturatedHigh;
  }
  return true;
}

void validate(const TieRodChannelConfig& c) {
  auto fail = [](const std::string& field, const std::string& message) {
    throw std::invalid_argument("tie_rod." + field + ": " + message);
  };
  if (c.node_id < 1 || c.node_id > 127) fail("node_id", "expected 1..127, got " + std::to_string(c.node_id));
  if (c.sync_period_ns < 100000 || c.sync_period_ns > 1000000000)
    fail("sync_rate_hz", "expected a SYNC period of 0.1 ms..1 s, got " + std::to_string(c.sync_period_ns) + " ns");
  if (c.heartbeat_timeout_ns < 0) fail("heartbeat_timeout_s", "expected >= 0");
  if (c.guard_period_ns < 0) fail("guard_period_s", "expected >= 0");
  if (c.pdo_timeout_ns <= 0) fail("pdo_timeout_s", "expected > 0");
  if (c.amplifier_settle_ns < 0) fail("amplifier_settle_s", "expected >= 0");
  if (c.pdo_words < 1 || c.pdo_words > 4) fail("pdo_words", "expected 1..4, got " + std::to_string(c.pdo_words));
  for (int w = 0; w < 2; ++w) {
    const char* wheel = w == 0 ? "fl" : "fr";
    if (c.analog_channel[w] >= c.pdo_words)
      fail(std::string("analog_channel_") + wheel, "expected 0.." + std::to_string(c.pdo_words - 1) + ", got " +
                                                       std::to_string(c.analog_channel[w]));
    if (!(std::isfinite(c.sensitivity_n_per_v[w]) && c.sensitivity_n_per_v[w] != 0.0))
      fail(std::string("sensitivity_n_per_v"), "expected a finite non-zero value");
    if (!std::isfinite(c.zero_offset_v[w]) || std::fabs(c.zero_offset_v[w]) > 10.0)
      fail(std::string("zero_offset_v"), "expected -10..10 V");
  }
}

TieRodChannel::TieRodChannel(const TieRodChannelConfig& config) : config_(config) { validate(config_); }

bool TieRodChannel::node_lost(std::int64_t now_ns) const noexcept {
  if (config_.guard_period_ns > 0 || config_.heartbeat_timeout_ns > 0) {
    const std::int64_t timeout = config_.guard_period_ns > 0 ? 3 * config_.guard_period_ns : config_.heartbeat_timeout_ns;
    const std::int64_t since = last_heartbeat_ns_ != INT64_MIN ? last_heartbeat_ns_ : started_ns_;
    return since != INT64_MIN && now_ns - since > timeout;
  }
  return false;
}

bool TieRodChannel::pdo_stale(std::int64_t now_ns) const noexcept {
  return last_pdo_ns_ == INT64_MIN || now_ns - last_pdo_ns_ > config_.pdo_timeout_ns;
}

std::size_t TieRodChannel::tick(std::int64_t now_ns, Frame* out, std::size_t capacity) noexcept {
  std::size_t n = 0;
  if (started_ns_ == INT64_MIN) started_ns_ = now_ns;
  if (node_lost(now_ns)) {
    if (!lost_reported_) {
      ++counters_.heartbeat_losses;
      lost_reported_ = true;
      start_pending_ = true;  // a node that comes back must be started again
      node_state_ = NmtState::unknown;
    }
  }
  if (start_pending_ && n < capacity) {
    out[n] = make_nmt_command(NmtCommand::start, config_.node_id);
    out[n].t_ns = now_ns;
    ++n;
    ++counters_.nmt_starts_sent;
    start_pending_ = false;
  }
  if (n < capacity && now_ns >= next_sync_ns_) {
    out[n] = make_sync();
    out[n].t_ns = now_ns;
    ++n;
    ++counters_.syncs_sent;
    last_sync_ns_ = now_ns;
    // Keep the grid; after a long gap restart it from now instead of bursting.
    next_sync_ns_ = (next_sync_ns_ == INT64_MIN || now_ns - next_sync_ns_ > config_.sync_period_ns)
                        ? now_ns + config_.sync_period_ns
                        : next_sync_ns_ + config_.sync_period_ns;
  }
  if (config_.guard_period_ns > 0 && n < capacity && now_ns >= next_guard_ns_) {
    Frame rtr;
    rtr.id = canopen::kHeartbeatBase + config_.node_id;
    rtr.kind = FrameKind::remote;
    rtr.length = 1;
    rtr.t_ns = now_ns;
    out[n++] = rtr;
    next_guard_ns_ = now_ns + config_.guard_period_ns;
  }
  return n;
}

void TieRodChannel::amplifier_state(int w, bool measuring, std::int64_t t_ns) noexcept {
  const auto k = static_cast<std::size_t>(w);
  if (measuring && !measuring_[k]) measure_since_ns_[k] = t_ns;
  measuring_[k] = measuring;
}

void TieRodChannel::set_amplifier_measuring(bool fl, bool fr, std::int64_t now_ns) noexcept {
  amplifier_state(0, fl, now_ns);
  amplifier_state(1, fr, now_ns);
}

Frame TieRodChannel::make_amplifier_command(bool reset_fl, bool reset_fr) const noexcept {
  Frame f;
  f.id = canopen::kRxPdo1Base + config_.node_id;
  f.length = 1;
  f.data[0] = static_cast<std::uint8_t>((reset_fl ? 1 : 0) | (reset_fr ? 2 : 0));
  return f;
}

bool TieRodChannel::on_frame(const Frame& f) noexcept {
  if (f.extended || f.fd) return false;
  const std::uint32_t node = config_.node_id;
  if (f.kind == FrameKind::data && f.id == canopen::kSyncId) {
    last_sync_ns_ = f.t_ns;  // the bus' own stamp of the SYNC beats the scheduled time
    return false;
  }
  if (f.id == canopen::kHeartbeatBase + node && f.kind == FrameKind::data && f.length >= 1) {
    last_heartbeat_ns_ = f.t_ns;
    lost_reported_ = false;
    const std::uint8_t state = f.data[0] & 0x7F;
    if (config_.guard_period_ns > 0) {
      const int toggle = (f.data[0] >> 7) & 1;
      if (last_toggle_ >= 0 && toggle == last_toggle_) ++counters_.guard_errors;
      last_toggle_ = toggle;
    }
    switch (state) {
      case 0:
        node_state_ = NmtState::boot_up;
        ++counters_.boot_ups;
        start_pending_ = true;  // the node was reset: start it again
        break;
      case 4: node_state_ = NmtState::stopped; break;
      case 5: node_state_ = NmtState::operational; break;
      case 127:
        node_state_ = NmtState::pre_operational;
        start_pending_ = true;
        break;
      default: node_state_ = NmtState::unknown; break;
    }
    return false;
  }
  if (f.kind != FrameKind::data) return false;
  if (f.id == canopen::kEmcyBase + node) {
    ++counters_.emergencies;
    return false;
  }
  if (f.id == canopen::kTxPdo1Base + node && config_.amplifier_feedback && f.length >= 1) {
    amplifier_state(0, (f.data[0] & 1) != 0, f.t_ns);
    amplifier_state(1, (f.data[0] & 2) != 0, f.t_ns);
    return false;
  }
  if (f.id != canopen::kTxPdo2Base + node) return false;
  std::array<AnalogInput, 4> in{};
  if (!decode_analog_inputs(f, in, config_.pdo_words)) {
    ++counters_.short_pdos;
    return false;
  }
  ++counters_.pdos;
  // A PDO receiving a pre-operational node would not send PDOs; seeing one means operational.
  if (node_state_ == NmtState::unknown || node_state_ == NmtState::boot_up) node_state_ = NmtState::operational;
  last_pdo_ns_ = f.t_ns;
  TieRodSample s;
  const bool sync_recent = last_sync_ns_ != INT64_MIN && f.t_ns >= last_sync_ns_ &&
                           f.t_ns - last_sync_ns_ <= config_.sync_period_ns;
  s.t_ns = sync_recent ? last_sync_ns_ : f.t_ns;
  const bool lost = node_lost(f.t_ns);
  for (int w = 0; w < 2; ++w) {
    const auto k = static_cast<std::size_t>(w);
    const AnalogInput& a = in[config_.analog_channel[k]];
    std::uint8_t flags = 0;
    if (a.saturated) flags |= tie_rod_flag::saturated, ++counters_.saturated_words;
    if (!measuring_[k]) {
      flags |= tie_rod_flag::amplifier_reset;
    } else if (measure_since_ns_[k] != INT64_MIN && f.t_ns - measure_since_ns_[k] < config_.amplifier_settle_ns) {
      flags |= tie_rod_flag::amplifier_settling;
    }
    if (node_state_ != NmtState::operational) flags |= tie_rod_flag::node_not_operational;
    if (lost) flags |= tie_rod_flag::node_lost;
    if (!sync_recent) flags |= tie_rod_flag::no_sync;
    s.volts[k] = a.volts;
    s.flags[k] = flags;
    // docs/method.md 7.1: force = (U - U0) * sensitivity; invalid samples carry 0, never a stale number.
    s.force_n[k] = flags ? 0.0 : (a.volts - config_.zero_offset_v[k]) * config_.sensitivity_n_per_v[k];
  }
  latest_ = s;
  return true;
}

}  // namespace tyrefric::can
