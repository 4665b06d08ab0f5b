#pragma once
// Private: parse the `[can]` table of the TOML config with the shared TableReader (key
// paths in errors, unknown keys rejected). The estimator's loader skips "can" at the root
// and hands the table here:
//
//   tyrefric::can::parse_can_config(*root["can"].as_table(), context);
//
// Schema (SI, units in key names; see python/tyrefric/data/golf_mk5_variant.toml):
//   [can.supervision]  recovery_frames, kernel_drop_holdoff_s, bus_off_holdoff_s
//   [can.buses.<name>] dbc (a name or a list, merged), interface, dbc_strict (false: read the
//                      DBCs like cantools strict=False), fd (receive CAN FD frames live). Bus indices (Frame::bus)
//                      follow the bus names in sorted order (TOML tables are unordered);
//                      use SignalSupervisor::bus_index(name or interface).
//   [can.tie_rod]      bus, node_id, sync_rate_hz, heartbeat_timeout_s, guard_period_s,
//                      pdo_timeout_s, amplifier_settle_s, amplifier_feedback, pdo_words,
//                      analog_channel_fl, analog_channel_fr, zero_offset_v, timeout_s, latency_s
//   [can.estimator]    rate_hz (sampling and estimator rate, default 200)
//   [can.signals.<input>] bus, message, signal, unit, gain, bias, timeout_s, latency_s,
//                      counter, checksum, checksum_kind (xor8 | crc8_sae_j1850 | autosar_e2e_p1 |
//                      autosar_e2e_p2), e2e_data_id + e2e_data_id_mode (P1), e2e_data_ids (P2,
//                      16 values), valid_signal, sign_signal (1-bit sign of a magnitude)
#include <toml++/toml.h>

#include <array>
#include <string>

#include "config/table_reader.hpp"
#include "tyrefric/can/signal_supervisor.hpp"

namespace tyrefric::can {

struct CanConfigContext {
  std::string dbc_directory;                            // resolves relative `dbc` names
  std::array<double, 2> tie_rod_sensitivity_n_per_v{{1000.0, 1000.0}};  // sensors.tie_rod
  std::string prefix = "can";                           // key path of the table
};

CanConfig parse_can_config(const toml::table& can_table, const CanConfigContext& context);

}  // namespace tyrefric::can
