// The [can] section of the TOML config → CanConfig (see can_config.hpp for the schema).
#include "can/can_config.hpp"

#include <cmath>
#include <string>

namespace tyrefric::can {
namespace {

std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

bool is_absolute(const std::string& p) { return !p.empty() && p[0] == '/'; }

std::size_t bus_named(config::TableReader& r, const CanConfig& c, const std::string& name) {
  for (std::size_t b = 0; b < c.buses.size(); ++b) {
    if (c.buses[b].name == name) return b;
  }
  std::string known;
  for (const auto& b : c.buses) known += (known.empty() ? "" : ", ") + b.name;
  r.fail("bus", "expected one of the buses in can.buses (" + known + "), got \"" + name + "\"");
}

}  // namespace

CanConfig parse_can_config(const toml::table& table, const CanConfigContext& ctx) {
  config::TableReader r(table, ctx.prefix);
  CanConfig c;
  c.channel_names = ctx.channel_names;
  // The names a [can.signals.<name>] table may have, for messages.
  std::string mappable;
  for (const auto& n : ctx.channel_names) {
    if (!n.empty()) mappable += (mappable.empty() ? "" : ", ") + n;
  }
  if (auto s = r.table_if("supervision")) {
    const auto frames = s->has("recovery_frames") ? s->integer("recovery_frames") : 3;
    if (frames < 1 || frames > 10000) s->fail("recovery_frames", "expected 1..10000, got " + std::to_string(frames));
    c.supervision.recovery_frames = static_cast<unsigned>(frames);
    c.supervision.kernel_drop_holdoff_ns = seconds_to_ns(s->number_in_or("kernel_drop_holdoff_s", 0.0, 60.0, 0.1));
    c.supervision.bus_off_holdoff_ns = seconds_to_ns(s->number_in_or("bus_off_holdoff_s", 0.0, 60.0, 0.5));
    s->finish();
  }

  r.skip("buses");
  const toml::table* buses = table["buses"].as_table();
  if (!buses || buses->empty()) {
    r.fail("buses", buses ? "expected at least one bus, got an empty table"
                          : (table.contains("buses") ? "expected a table, got " + config::describe(*table.get("buses"))
                                                     : "required key is missing"));
  }
  std::vector<Database> databases;
  for (auto&& [key, node] : *buses) {
    const std::string name(key.str());
    if (!node.is_table()) r.fail("buses." + name, "expected a table, got " + config::describe(node));
    config::TableReader b(*node.as_table(), r.path("buses." + name));
    BusConfig bus;
    bus.name = name;
    std::vector<std::string> names;
    const toml::node* dbc_node = node.as_table()->get("dbc");
    if (dbc_node && dbc_node->is_array()) {
      b.skip("dbc");
      for (const auto& item : *dbc_node->as_array()) {
        if (!item.is_string()) b.fail("dbc", "expected a DBC name or a list of names, got an element " + config::describe(item));
        names.push_back(item.as_string()->get());
      }
      if (names.empty()) b.fail("dbc", "expected at least one DBC, got 0 elements");
    } else {
      names.push_back(b.string("dbc"));
    }
    for (const auto& dbc : names) {
      bus.dbc_paths.push_back(is_absolute(dbc) || ctx.dbc_directory.empty() ? dbc : ctx.dbc_directory + "/" + dbc);
    }
    bus.interface = b.string_or("interface", name);
    bus.dbc_strict = b.boolean_or("dbc_strict", true);
    bus.fd = b.boolean_or("fd", false);
    b.finish();
    try {
      databases.push_back(load_bus_database(bus));
    } catch (const std::invalid_argument& e) {
      b.fail("dbc", e.what());
    }
    c.buses.push_back(std::move(bus));
  }

  if (auto t = r.table_if("tie_rod")) {
    TieRodConfig& tr = c.tie_rod;
    tr.enabled = true;
    tr.bus = bus_named(*t, c, t->string("bus"));
    auto& ch = tr.channel;
    const auto node = t->integer("node_id");
    if (node < 1 || node > 127) t->fail("node_id", "expected 1..127, got " + std::to_string(node));
    ch.node_id = static_cast<std::uint8_t>(node);
    ch.sync_period_ns = seconds_to_ns(1.0 / t->number_in("sync_rate_hz", 1.0, 10000.0));
    ch.heartbeat_timeout_ns = seconds_to_ns(t->number_in_or("heartbeat_timeout_s", 0.0, 60.0, 0.3));
    ch.guard_period_ns = seconds_to_ns(t->number_in_or("guard_period_s", 0.0, 60.0, 0.0));
    ch.pdo_timeout_ns = seconds_to_ns(t->number_in_or("pdo_timeout_s", 1e-4, 10.0, 0.01));
    ch.amplifier_settle_ns = seconds_to_ns(t->number_in_or("amplifier_settle_s", 0.0, 10.0, 0.05));
    ch.amplifier_feedback = t->boolean_or("amplifier_feedback", true);
    const auto words = t->has("pdo_words") ? t->integer("pdo_words") : 4;
    if (words < 1 || words > 4) t->fail("pdo_words", "expected 1..4, got " + std::to_string(words));
    ch.pdo_words = static_cast<unsigned>(words);
    for (int w = 0; w < 2; ++w) {
      const std::string key = w == 0 ? "analog_channel_fl" : "analog_channel_fr";
      const auto v = t->has(key) ? t->integer(key) : w;
      if (v < 0 || v >= words) t->fail(key, "expected 0.." + std::to_string(words - 1) + ", got " + std::to_string(v));
      ch.analog_channel[static_cast<std::size_t>(w)] = static_cast<std::uint8_t>(v);
    }
    if (t->has("zero_offset_v")) {
      const Eigen::Vector2d z = t->vec2("zero_offset_v");
      ch.zero_offset_v = {z[0], z[1]};
    }
    ch.sensitivity_n_per_v = ctx.tie_rod_sensitivity_n_per_v;
    tr.channels = ctx.tie_rod_channels;
    tr.timeout_ns = seconds_to_ns(t->positive_or("timeout_s", 0.01));
    tr.latency_ns = seconds_to_ns(t->number_in_or("latency_s", 0.0, 1.0, 0.0));
    t->finish();
    try {
      validate(ch);
    } catch (const std::invalid_argument& e) {
      throw ConfigError("", std::string(ctx.prefix) + "." + e.what());
    }
  }

  r.skip("signals");
  if (const toml::node* sig_node = table.get("signals")) {
    const toml::table* signals = sig_node->as_table();
    if (!signals) r.fail("signals", "expected a table, got " + config::describe(*sig_node));
    for (auto&& [key, node] : *signals) {
      const std::string name(key.str());
      SignalMapping m;
      m.name = name;
      bool known = false;
      for (std::size_t k = 0; k < ctx.channel_names.size(); ++k) {
        if (!name.empty() && name == ctx.channel_names[k]) m.channel = k, known = true;
      }
      if (!known) r.fail("signals." + name, "unknown estimator input (expected one of " + mappable + ")");
      if (!node.is_table()) r.fail("signals." + name, "expected a table, got " + config::describe(node));
      config::TableReader s(*node.as_table(), r.path("signals." + name));
      m.bus = bus_named(s, c, s.string("bus"));
      m.message = s.string("message");
      m.signal = s.string("signal");
      const Database& db = databases[m.bus];
      const Message* msg = db.find(m.message);
      if (!msg) s.fail("message", "no message \"" + m.message + "\" in " + db.source);
      const Signal* sig = msg->find_signal(m.signal);
      if (!sig) s.fail("signal", "no signal \"" + m.signal + "\" in message " + m.message + " of " + db.source);
      const std::string unit = s.string_or("unit", sig->unit);
      try {
        m.unit_factor = unit_to_si(unit);
      } catch (const std::invalid_argument& e) {
        s.fail("unit", std::string(e.what()).substr(6));  // drop the "unit: " prefix
      }
      m.gain = s.number_or("gain", 1.0);
      if (!(m.gain != 0.0)) s.fail("gain", "expected a non-zero number");
      m.bias = s.number_or("bias", 0.0);
      m.timeout_ns = seconds_to_ns(s.positive_or("timeout_s", 0.1));
      m.latency_ns = seconds_to_ns(s.number_in_or("latency_s", 0.0, 1.0, 0.0));
      auto same_message_signal = [&](const char* k) {
        std::string v = s.string_or(k, "");
        if (!v.empty() && !msg->find_signal(v)) s.fail(k, "no signal \"" + v + "\" in message " + m.message);
        return v;
      };
      m.counter = same_message_signal("counter");
      m.checksum = same_message_signal("checksum");
      m.valid_signal = same_message_signal("valid_signal");
      m.sign_signal = same_message_signal("sign_signal");
      const std::string kind = s.choice_or("checksum_kind", {"none", "xor8", "crc8_sae_j1850", "autosar_e2e_p1", "autosar_e2e_p2"},
                                           m.checksum.empty() ? "none" : "");
      if (!m.checksum.empty() && (kind == "none" || kind.empty())) {
        s.fail("checksum_kind", "required with checksum (xor8, crc8_sae_j1850, autosar_e2e_p1 or autosar_e2e_p2)");
      }
      if (m.checksum.empty() && kind != "none") s.fail("checksum", "required with checksum_kind");
      ChecksumSpec& cs = m.checksum_spec;
      cs.kind = kind == "xor8"             ? ChecksumKind::xor8
                : kind == "crc8_sae_j1850" ? ChecksumKind::crc8_sae_j1850
                : kind == "autosar_e2e_p1" ? ChecksumKind::autosar_e2e_p1
                : kind == "autosar_e2e_p2" ? ChecksumKind::autosar_e2e_p2
                                           : ChecksumKind::none;
      if (cs.kind == ChecksumKind::autosar_e2e_p1) {
        const auto id = s.integer("e2e_data_id");
        if (id < 0 || id > 0xFFFF) s.fail("e2e_data_id", "expected 0..65535, got " + std::to_string(id));
        cs.data_id = static_cast<std::uint16_t>(id);
        const std::string mode = s.choice_or("e2e_data_id_mode", {"both", "alternating", "low", "nibble"}, "both");
        cs.data_id_mode = mode == "alternating" ? E2eDataIdMode::alternating
                          : mode == "low"       ? E2eDataIdMode::low
                          : mode == "nibble"    ? E2eDataIdMode::nibble
                                                : E2eDataIdMode::both;
      } else if (cs.kind == ChecksumKind::autosar_e2e_p2) {
        s.skip("e2e_data_ids");
        const toml::node* ids = node.as_table()->get("e2e_data_ids");
        const toml::array* list = ids ? ids->as_array() : nullptr;
        if (!list || list->size() != 16) {
          s.fail("e2e_data_ids", ids ? "expected a list of 16 Data IDs (one per counter value), got " + config::describe(*ids)
                                     : "required with checksum_kind = \"autosar_e2e_p2\" (16 Data IDs, one per counter value)");
        }
        for (std::size_t k = 0; k < 16; ++k) {
          const auto v = (*list)[k].value<std::int64_t>();
          if (!v || *v < 0 || *v > 255) s.fail("e2e_data_ids", "element " + std::to_string(k) + ": expected 0..255");
          cs.data_id_list[k] = static_cast<std::uint8_t>(*v);
        }
      }
      s.finish();
      c.signals.push_back(std::move(m));
    }
  }
  if (auto e = r.table_if("estimator")) {
    // The rate at which the supervised inputs are sampled and the estimator steps.
    c.estimator_rate_hz = e->number_in_or("rate_hz", 1.0, 10000.0, c.estimator_rate_hz);
    e->finish();
  }
  r.finish();
  // The supervisor's own checks (checksum alignment, double mapping) with key paths.
  try {
    SignalSupervisor check(c);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw ConfigError("", e.what());
  }
  return c;
}

}  // namespace tyrefric::can
