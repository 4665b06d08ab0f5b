// Signal supervision: decode plans per mapped input, quality bits with hysteresis.
#include "tyrefric/can/signal_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>


namespace tyrefric::can {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

Database load_bus_database(const BusConfig& bus) {
  if (bus.dbc_paths.empty()) throw std::invalid_argument("bus '" + bus.name + "': expected at least one DBC");
  const DbcOptions options{bus.dbc_strict};
  Database merged = load_dbc(bus.dbc_paths.front(), options);
  for (std::size_t k = 1; k < bus.dbc_paths.size(); ++k) {
    Database more = load_dbc(bus.dbc_paths[k], options);
    for (auto& m : more.messages) {
      if (merged.find(m.id, m.extended) || merged.find(m.name)) {
        throw std::invalid_argument("message '" + m.name + "' (id " + std::to_string(m.id) +
                                    ") of " + more.source + " clashes with " + merged.source);
      }
      merged.messages.push_back(std::move(m));
    }
    merged.source += "+" + more.source;
  }
  return merged;
}

double unit_to_si(const std::string& unit) {
  struct Entry {
    const char* name;
    double factor;
  };
  static const Entry table[] = {
      {"", 1.0},         {"-", 1.0},        {"rad", 1.0},           {"rad/s", 1.0},        {"m/s", 1.0},
      {"m/s^2", 1.0},    {"m/s2", 1.0},     {"m/s/s", 1.0},         {"N", 1.0},            {"V", 1.0},
      {"s", 1.0},        {"deg", kPi / 180}, {"deg/s", kPi / 180},  {"km/h", 1.0 / 3.6},   {"kph", 1.0 / 3.6},
      {"rpm", 2 * kPi / 60}, {"g", 9.80665}, {"kN", 1000.0},        {"mV", 1e-3},          {"ms", 1e-3},
      {"%", 0.01},
      // As real DBCs write them (VW PQ, opendbc vw_pq.dbc): German and decorated spellings.
      // "Â°" is what cantools makes of a UTF-8 "°" read as cp1252.
      {"Grad", kPi / 180}, {"\u00B0", kPi / 180}, {"\u00B0Grad", kPi / 180}, {"\u00C2\u00B0Grad", kPi / 180},
      {"deg/sec", kPi / 180}, {"deg/sek", kPi / 180}, {"Grad/s", kPi / 180}, {"Grad/sec", kPi / 180},
      {"Grad/sek", kPi / 180}, {"\u00B0/s", kPi / 180}, {"\u00B0Grad/s", kPi / 180}, {"\u00C2\u00B0Grad/s", kPi / 180},
      {"U/min", 2 * kPi / 60}, {"1/min", 2 * kPi / 60}, {"m/s\u00B2", 1.0}, {"Unit_MeterPerSeconSquar", 1.0},
      {"Unit_KiloMeterPerHour", 1.0 / 3.6}, {"Unit_DegreOfArc", kPi / 180}, {"Unit_DegreOfArcPerSecon", kPi / 180},
  };
  for (const auto& e : table) {
    if (unit == e.name) return e.factor;
  }
  std::string known;
  for (const auto& e : table) {
    if (std::string(e.name) == "Grad") break;  // the DBC spellings that follow are aliases
    if (*e.name) known += std::string(known.empty() ? "" : ", ") + e.name;
  }
  throw std::invalid_argument("unit: expected one of " + known + ", a DBC spelling of them (Grad/sec, \u00B0Grad, U/min, "
                              "...; docs/can.md) or empty, got '" + unit + "'");
}

struct SignalSupervisor::Plan {
  struct Mapped {
    std::size_t input = 0;
    std::size_t bus = 0;
    int message = -1;
    std::size_t signal = 0;
    int counter = -1;
    std::int64_t counter_modulus = 0;
    int checksum = -1;
    std::size_t checksum_byte = 0;
    int sign = -1;  // signal index of the sign bit (1 = negative), -1 = none
    int valid = -1;
    bool check_range = false;
    bool overruns = false;  // lenient DBC: the signal may lie beyond the frame
    double minimum = 0.0, maximum = 0.0;
    double scale = 1.0, bias = 0.0;
    std::int64_t latency_ns = 0;
  };
  std::vector<Mapped> mapped;
  std::vector<std::vector<std::vector<std::size_t>>> by_message;  // [bus][message] → mapped indices
  std::vector<double> values;
  std::vector<std::uint8_t> present;
};

struct SignalSupervisor::State {
  struct PerInput {
    bool configured = false;
    bool has_value = false;
    double value = 0.0;
    std::int64_t t_ns = 0;
    std::int64_t timeout_ns = 0;
    std::size_t bus = 0;
    std::uint16_t latched = 0;
    unsigned good_run = 0;
    std::int64_t last_counter = -1;
  };
  std::array<PerInput, kMaxChannels> inputs{};
  std::vector<std::int64_t> drop_until_ns;
  std::vector<std::int64_t> last_t_ns;
  std::vector<BusStateModel> bus_state;
  std::vector<std::uint8_t> link_down;
};

SignalSupervisor::SignalSupervisor(const CanConfig& config)
    : config_(config), plan_(new Plan), state_(new State) {
  if (config_.buses.empty()) throw std::invalid_argument("can.buses: expected at least one bus");
  if (config_.buses.size() > 255) throw std::invalid_argument("can.buses: at most 255 buses");
  for (const auto& bus : config_.buses) decoders_.emplace_back(load_bus_database(bus));
  plan_->by_message.resize(decoders_.size());
  std::size_t widest = 1;
  for (std::size_t b = 0; b < decoders_.size(); ++b) {
    plan_->by_message[b].resize(decoders_[b].database().messages.size());
    widest = std::max(widest, decoders_[b].max_signal_count());
  }
  plan_->values.resize(widest);
  plan_->present.resize(widest);
  state_->drop_until_ns.assign(decoders_.size(), INT64_MIN);
  state_->last_t_ns.assign(decoders_.size(), INT64_MIN);
  state_->bus_state.resize(decoders_.size());
  state_->link_down.assign(decoders_.size(), 0);

  if (config_.channel_names.size() > kMaxChannels) {
    throw std::invalid_argument("can: at most " + std::to_string(kMaxChannels) + " channels");
  }
  for (const auto& m : config_.signals) {
    const std::string where = std::string("can.signals.") + m.name;
    if (m.bus >= decoders_.size()) throw std::invalid_argument(where + ".bus: no bus " + std::to_string(m.bus));
    const auto i = m.channel;
    if (i >= kMaxChannels) throw std::invalid_argument(where + ": channel " + std::to_string(i) + " out of range");
    if (state_->inputs[i].configured) throw std::invalid_argument(where + ": mapped twice");
    const Database& db = decoders_[m.bus].database();
    const Message* msg = db.find(m.message);
    if (!msg) throw std::invalid_argument(where + ".message: no message '" + m.message + "' in " + db.source);
    auto index_of = [&](const std::string& name, const char* key) -> int {
      for (std::size_t k = 0; k < msg->signals.size(); ++k) {
        if (msg->signals[k].name == name) return static_cast<int>(k);
      }
      throw std::invalid_argument(where + "." + key + ": no signal '" + name + "' in message '" + m.message + "' of " + db.source);
    };
    Plan::Mapped p;
    p.input = i;
    p.bus = m.bus;
    p.message = decoders_[m.bus].find(msg->id, msg->extended);
    p.signal = static_cast<std::size_t>(index_of(m.signal, "signal"));
    const Signal& sig = msg->signals[p.signal];
    if (!m.counter.empty()) {
      p.counter = index_of(m.counter, "counter");
      const unsigned size = msg->signals[static_cast<std::size_t>(p.counter)].size;
      if (size > 32) throw std::invalid_argument(where + ".counter: expected a counter of at most 32 bits, got " + std::to_string(size));
      p.counter_modulus = can::counter_modulus(m.checksum_spec.kind, size);
    }
    if (!m.checksum.empty()) {
      p.checksum = index_of(m.checksum, "checksum");
      const Signal& cs = msg->signals[static_cast<std::size_t>(p.checksum)];
      const bool aligned = cs.size == 8 && ((cs.byte_order == ByteOrder::little_endian && cs.start_bit % 8 == 0) ||
                                            (cs.byte_order == ByteOrder::big_endian && cs.start_bit % 8 == 7));
      if (!aligned) throw std::invalid_argument(where + ".checksum: expected an 8-bit signal on a byte boundary");
      if (m.checksum_spec.kind == ChecksumKind::none) throw std::invalid_argument(where + ".checksum_kind: required with checksum");
      const bool e2e = m.checksum_spec.kind == ChecksumKind::autosar_e2e_p1 || m.checksum_spec.kind == ChecksumKind::autosar_e2e_p2;
      if (e2e && p.counter < 0) throw std::invalid_argument(where + ".counter: required with an AUTOSAR E2E checksum (the Data ID depends on it)");
      p.checksum_byte = cs.start_bit / 8;
    }
    if (!m.valid_signal.empty()) p.valid = index_of(m.valid_signal, "valid_signal");
    if (!m.sign_signal.empty()) {
      p.sign = index_of(m.sign_signal, "sign_signal");
      if (msg->signals[static_cast<std::size_t>(p.sign)].size != 1) {
        throw std::invalid_argument(where + ".sign_signal: expected a 1-bit signal, got " +
                                    std::to_string(msg->signals[static_cast<std::size_t>(p.sign)].size) + " bits");
      }
    }
    p.check_range = sig.minimum < sig.maximum;
    p.overruns = sig.overruns_message;
    p.minimum = sig.minimum, p.maximum = sig.maximum;
    p.scale = m.unit_factor * m.gain;
    p.bias = m.bias;
    p.latency_ns = m.latency_ns;
    plan_->by_message[m.bus][static_cast<std::size_t>(p.message)].push_back(plan_->mapped.size());
    plan_->mapped.push_back(p);
    auto& st = state_->inputs[i];
    st.configured = true, st.timeout_ns = m.timeout_ns, st.bus = m.bus;
  }
  if (config_.tie_rod.enabled) {
    if (config_.tie_rod.bus >= decoders_.size()) throw std::invalid_argument("can.tie_rod.bus: no such bus");
    tie_rod_.reset(new TieRodChannel(config_.tie_rod.channel));
    for (std::size_t in : config_.tie_rod.channels) {
      if (in >= kMaxChannels) throw std::invalid_argument("can.tie_rod: channel " + std::to_string(in) + " out of range");
      auto& st = state_->inputs[in];
      const std::string name = in < config_.channel_names.size() ? config_.channel_names[in] : std::to_string(in);
      if (st.configured) throw std::invalid_argument("can.signals." + name + ": also fed by can.tie_rod");
      st.configured = true, st.timeout_ns = config_.tie_rod.timeout_ns, st.bus = config_.tie_rod.bus;
    }
  }
}

SignalSupervisor::~SignalSupervisor() = default;

const BusStateModel& SignalSupervisor::bus_state(std::size_t bus) const noexcept { return state_->bus_state[bus]; }

int SignalSupervisor::bus_index(const std::string& interface) const noexcept {
  for (std::size_t b = 0; b < config_.buses.size(); ++b) {
    if (config_.buses[b].interface == interface || config_.buses[b].name == interface) return static_cast<int>(b);
  }
  return -1;
}

std::vector<std::vector<IdFilter>> SignalSupervisor::needed_ids() const {
  std::vector<std::vector<IdFilter>> ids(config_.buses.size());
  auto add = [&](std::size_t bus, std::uint32_t id, bool extended) {
    auto& v = ids[bus];
    for (const auto& f : v) {
      if (f.id == id && f.extended == extended) return;
    }
    v.push_back({id, extended});
  };
  for (const auto& p : plan_->mapped) {
    const auto& m = decoders_[p.bus].database().messages[static_cast<std::size_t>(p.message)];
    add(p.bus, m.id, m.extended);
  }
  if (tie_rod_) {
    const std::uint32_t node = config_.tie_rod.channel.node_id;
    for (std::uint32_t id : {canopen::kSyncId, canopen::kEmcyBase + node, canopen::kTxPdo1Base + node,
                             canopen::kTxPdo2Base + node, canopen::kHeartbeatBase + node}) {
      add(config_.tie_rod.bus, id, false);
    }
  }
  return ids;
}

void SignalSupervisor::accept(std::size_t i, double value, std::int64_t t_ns, std::uint16_t faults) noexcept {
  auto& st = state_->inputs[i];
  // A value that failed its checksum or that the source calls invalid is not taken: the
  // old one keeps ageing, flagged.
  if (!(faults & (quality::checksum_failure | quality::invalid)) && std::isfinite(value)) {
    st.value = value;
    st.t_ns = t_ns;
    st.has_value = true;
  }
  if (faults) {
    st.latched |= faults;
    st.good_run = 0;
  } else if (++st.good_run >= config_.supervision.recovery_frames) {
    st.latched = 0;
  }
}

void SignalSupervisor::on_frame(const Frame& f) noexcept {
  ++counters_.frames;
  if (f.bus >= decoders_.size()) {
    ++counters_.unknown_ids;
    return;
  }
  const std::size_t bus = f.bus;
  if (f.kind == FrameKind::error) {
    state_->bus_state[bus].on_frame(f);
    return;
  }
  if (f.local) {
    ++counters_.local_frames;
    if (tie_rod_ && bus == config_.tie_rod.bus && f.kind == FrameKind::data && !f.extended && f.id == canopen::kSyncId) {
      tie_rod_->on_frame(f);
    }
    return;
  }
  if (f.t_ns < state_->last_t_ns[bus]) ++counters_.time_reversals;
  state_->last_t_ns[bus] = f.t_ns;
  if (tie_rod_ && bus == config_.tie_rod.bus && tie_rod_->on_frame(f)) {
    const TieRodSample& s = tie_rod_->latest();
    for (int w = 0; w < 2; ++w) {
      const auto flags = s.flags[static_cast<std::size_t>(w)];
      std::uint16_t faults = 0;
      if (flags & tie_rod_flag::saturated) faults |= quality::saturated | quality::invalid;
      if (flags & ~tie_rod_flag::saturated) faults |= quality::invalid;
      const std::size_t input = config_.tie_rod.channels[static_cast<std::size_t>(w)];
      accept(input, s.force_n[static_cast<std::size_t>(w)], s.t_ns - config_.tie_rod.latency_ns, faults);
    }
  }
  const Decoder& decoder = decoders_[bus];
  const DecodeResult r = decoder.decode(f, plan_->values.data(), plan_->present.data());
  if (r.status == DecodeStatus::unknown_id || r.status == DecodeStatus::not_data_frame) {
    if (r.status == DecodeStatus::unknown_id) ++counters_.unknown_ids;
    return;
  }
  const auto& mapped = plan_->by_message[bus][static_cast<std::size_t>(r.message)];
  // A lenient-mode signal beyond the frame is absent; the rest of the frame is good.
  const bool decoded = r.status == DecodeStatus::ok || r.status == DecodeStatus::longer_than_defined ||
                       r.status == DecodeStatus::signal_beyond_frame;
  if (!decoded) ++counters_.decode_errors;
  for (std::size_t k : mapped) {
    const Plan::Mapped& p = plan_->mapped[k];
    auto& st = state_->inputs[p.input];
    if (!decoded) {
      accept(p.input, 0.0, f.t_ns - p.latency_ns, quality::invalid);
      continue;
    }
    std::uint16_t faults = 0;
    std::int64_t counter_raw = 0;
    if (p.counter >= 0) {
      decoder.raw_value(r.message, static_cast<std::size_t>(p.counter), f, counter_raw);
      counter_raw &= p.counter_modulus == 15 ? 15 : p.counter_modulus - 1;
    }
    if (p.checksum >= 0) {
      const std::size_t len = decoder.database().messages[static_cast<std::size_t>(r.message)].length;
      const std::uint8_t want = expected_checksum(config_.signals[k].checksum_spec, f.data.data(), len, p.checksum_byte,
                                                  static_cast<std::uint8_t>(counter_raw));
      if (f.data[p.checksum_byte] != want) {
        faults |= quality::checksum_failure;
        ++counters_.checksum_failures;
      }
    }
    if (p.counter >= 0 && !(faults & quality::checksum_failure)) {
      const std::int64_t raw = counter_raw;
      // E2E P1 counters run 0..14; 15 is never sent, so it is a fault too.
      if (raw >= p.counter_modulus || (st.last_counter >= 0 && raw != (st.last_counter + 1) % p.counter_modulus)) {
        faults |= quality::counter_gap;
        ++counters_.counter_gaps;
      }
      st.last_counter = raw;
    }
    if (p.valid >= 0 && plan_->present[static_cast<std::size_t>(p.valid)] && plan_->values[static_cast<std::size_t>(p.valid)] == 0.0) {
      faults |= quality::invalid;
    }
    if (!plan_->present[p.signal]) {
      // Multiplexed out in this frame, or (lenient DBC) beyond this frame's bytes.
      if (r.status == DecodeStatus::signal_beyond_frame && p.overruns) accept(p.input, 0.0, f.t_ns - p.latency_ns, quality::invalid);
      continue;
    }
    double v = plan_->values[p.signal];
    // Magnitude + sign bit (VW: LW1_LRW + LW1_LRW_Sign): the range check is on the magnitude.
    const bool negative = p.sign >= 0 && plan_->present[static_cast<std::size_t>(p.sign)] &&
                          plan_->values[static_cast<std::size_t>(p.sign)] != 0.0;
    if (p.check_range && ((p.sign < 0 && v <= p.minimum) || v >= p.maximum)) faults |= quality::saturated;
    if (negative) v = -v;
    accept(p.input, v * p.scale + p.bias, f.t_ns - p.latency_ns, faults);
  }
}

void SignalSupervisor::on_kernel_drops(std::size_t bus, std::uint64_t dropped, std::int64_t now_ns) noexcept {
  if (bus >= state_->drop_until_ns.size() || dropped == 0) return;
  state_->drop_until_ns[bus] = now_ns + config_.supervision.kernel_drop_holdoff_ns;
  for (auto& st : state_->inputs) {
    if (st.configured && st.bus == bus) st.good_run = 0, st.latched |= quality::kernel_drop;
  }
}

void SignalSupervisor::on_link(std::size_t bus, LinkState link, std::int64_t now_ns) noexcept {
  if (bus >= state_->link_down.size()) return;
  const bool down = link != LinkState::up;
  if (!down && state_->link_down[bus]) state_->bus_state[bus].restart(now_ns);
  state_->link_down[bus] = down ? 1 : 0;
  if (!down) return;
  for (auto& st : state_->inputs) {
    if (st.configured && st.bus == bus) st.good_run = 0, st.latched |= quality::link_down;
  }
}

std::size_t SignalSupervisor::tick(std::int64_t now_ns, Frame* out, std::size_t capacity) noexcept {
  if (!tie_rod_) return 0;
  const std::size_t n = tie_rod_->tick(now_ns, out, capacity);
  for (std::size_t k = 0; k < n; ++k) out[k].bus = static_cast<std::uint8_t>(config_.tie_rod.bus);
  return n;
}

SupervisedSample SignalSupervisor::sample(std::int64_t now_ns) noexcept {
  SupervisedSample s;
  s.t_ns = now_ns;
  for (std::size_t i = 0; i < kMaxChannels; ++i) {
    auto& st = state_->inputs[i];
    if (!st.configured) continue;  // not mapped: 0, not supervised (the pipeline decides what that means)
    s.mapped |= 1u << i;
    std::uint16_t q = st.latched;
    if (!st.has_value) {
      q |= quality::never_received | quality::stale;
      s.age_ns[i] = INT64_MAX;
    } else {
      s.age_ns[i] = now_ns - st.t_ns;
      if (s.age_ns[i] > st.timeout_ns) {
        st.latched |= quality::stale;  // stays until recovery_frames fresh frames
        st.good_run = 0;
        q |= quality::stale;
      }
    }
    if (now_ns < state_->drop_until_ns[st.bus]) q |= quality::kernel_drop;
    if (state_->link_down[st.bus]) q |= quality::link_down;
    const BusStateModel& bs = state_->bus_state[st.bus];
    if (bs.state() == BusState::bus_off ||
        (bs.last_bus_off_ns() != INT64_MIN && now_ns - bs.last_change_ns() < config_.supervision.bus_off_holdoff_ns)) {
      q |= quality::bus_off;
    }
    s.quality[i] = q;
    s.value[i] = st.has_value ? st.value : 0.0;
    if (q) s.stale_signals |= 1u << i;
  }
  return s;
}

}  // namespace tyrefric::can
