#pragma once
// Private: parse the `[can]` table of the TOML config with the shared TableReader (key
// paths in errors, unknown keys rejected). The pipeline's loader (pipeline/config.hpp) says
// which channels exist (the estimator's input signals) and hands the table here:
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
//   [can.signals.<channel>] bus, message, signal, unit, gain, bias, timeout_s, latency_s,
//                      counter, checksum, checksum_kind (xor8 | crc8_sae_j1850 | autosar_e2e_p1 |
//                      autosar_e2e_p2), e2e_data_id + e2e_data_id_mode (P1), e2e_data_ids (P2,
//                      16 values), valid_signal, sign_signal (1-bit sign of a magnitude)
#include <toml++/toml.h>

#include <array>
#include <string>
#include <vector>

#include "config/table_reader.hpp"
#include "tyrefric/can/signal_supervisor.hpp"

namespace tyrefric::can {

struct CanConfigContext {
  std::string dbc_directory;                            // resolves relative `dbc` names
  // Channel c's name ([can.signals.<name>]); "" = a channel no signal may feed (e.g. the time).
  std::vector<std::string> channel_names;
  std::array<std::size_t, 2> tie_rod_channels{{0, 0}};  // channels of the CANopen FL / FR forces
  std::array<double, 2> tie_rod_sensitivity_n_per_v{{0.0, 0.0}};  // chain sensitivity [N/V]
  std::string prefix = "can";                           // key path of the table
};

CanConfig parse_can_config(const toml::table& can_table, const CanConfigContext& context);

}  // namespace tyrefric::can
