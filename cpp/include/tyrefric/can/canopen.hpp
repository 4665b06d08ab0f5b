#pragma once
// The tie-rod force channel over CANopen (docs/method.md 1, 7.1): a Beckhoff BK5150 coupler
// with a KL3132 carries the two Kistler 5073A charge-amplifier outputs (±10 V) in TxPDO2
// (COB-ID 0x280 + node) as little-endian int16 words, V = raw·10/32768, where 0x8000 and
// 0x7FFF are the saturation codes. This is the small master side the ECU needs: NMT
// "start remote node" at start-up (the coupler sends no PDOs before it) and again after a
// boot-up, SYNC at the configured rate so every force sample carries the time stamp of
// the SYNC that latched it, heartbeat (or node-guarding) loss detection, volts → newtons
// through the calibrated chain sensitivity, and the amplifiers' reset/measure state
// (samples during reset, and for a settling time after it, are invalid).
// Not a general CANopen stack: no SDO, no PDO mapping, one node.
#include <array>
#include <cstdint>

#include "tyrefric/can/frame.hpp"

namespace tyrefric::can {

namespace canopen {
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTxPdo1Base = 0x180;
inline constexpr std::uint32_t kRxPdo1Base = 0x200;
inline constexpr std::uint32_t kTxPdo2Base = 0x280;
inline constexpr std::uint32_t kHeartbeatBase = 0x700;
inline constexpr std::int16_t kSaturatedLow = static_cast<std::int16_t>(-32768);  // 0x8000
inline constexpr std::int16_t kSaturatedHigh = 32767;                           // 0x7FFF
}  // namespace canopen

enum class NmtState : std::uint8_t {
  boot_up = 0,
  stopped = 4,
  operational = 5,
  pre_operational = 127,
  unknown = 255,  // nothing heard yet
};

enum class NmtCommand : std::uint8_t {
  start = 1,
  stop = 2,
  enter_pre_operational = 128,
  reset_node = 129,
  reset_communication = 130,
};

Frame make_nmt_command(NmtCommand command, std::uint8_t node_id) noexcept;
Frame make_sync() noexcept;

// One KL3132 word.
struct AnalogInput {
  std::int16_t raw = 0;
  double volts = 0.0;      // raw·10/32768 [V]
  bool saturated = false;  // raw is 0x8000 or 0x7FFF
};

// Decodes the four analog inputs of a TxPDO2 payload; false if shorter than 2·count bytes.
bool decode_analog_inputs(const Frame& frame, std::array<AnalogInput, 4>& inputs, unsigned count = 4) noexcept;

struct TieRodChannelConfig {
  std::uint8_t node_id = 1;                    // CANopen node id of the BK5150 (1..127)
  std::int64_t sync_period_ns = 2000000;       // SYNC period [ns] (500 Hz)
  std::int64_t heartbeat_timeout_ns = 300000000;  // no heartbeat for this long = lost [ns]; 0 = not checked
  std::int64_t guard_period_ns = 0;            // > 0: node guarding (RTR) instead of heartbeat [ns]
  std::int64_t pdo_timeout_ns = 10000000;      // no TxPDO2 for this long = stale [ns]
  std::int64_t amplifier_settle_ns = 50000000;  // invalid after reset → measure [ns]
  std::array<std::uint8_t, 2> analog_channel{{0, 1}};    // AI index for fl, fr
  std::array<double, 2> sensitivity_n_per_v{{1000.0, 1000.0}};  // chain sensitivity, tension > 0 [N/V]
  std::array<double, 2> zero_offset_v{{0.0, 0.0}};       // amplifier output at zero force [V]
  bool amplifier_feedback = true;              // TxPDO1 DI bits report measure(1)/reset(0)
  unsigned pdo_words = 4;                      // analog words present in TxPDO2 (2 with one KL3132... see DBC)
};

// Throws std::invalid_argument naming the field for a bad configuration.
void validate(const TieRodChannelConfig& config);

// Per-wheel validity bits of a tie-rod sample.
namespace tie_rod_flag {
inline constexpr std::uint8_t saturated = 0x01;          // 0x8000 / 0x7FFF
inline constexpr std::uint8_t amplifier_reset = 0x02;    // amplifier in reset
inline constexpr std::uint8_t amplifier_settling = 0x04;  // just left reset
inline constexpr std::uint8_t node_not_operational = 0x08;
inline constexpr std::uint8_t node_lost = 0x10;          // heartbeat/guarding lost
inline constexpr std::uint8_t no_sync = 0x20;            // PDO without a preceding SYNC in the last period
}  // namespace tie_rod_flag

struct TieRodSample {
  std::int64_t t_ns = 0;                    // stamp of the SYNC that latched the inputs [ns]
  std::array<double, 2> force_n{{0, 0}};    // fl, fr tie-rod force, tension > 0 [N]; 0 when invalid
  std::array<double, 2> volts{{0, 0}};      // amplifier output [V]
  std::array<std::uint8_t, 2> flags{{0, 0}};  // tie_rod_flag bits; 0 = valid
  bool valid(int wheel) const noexcept { return flags[static_cast<std::size_t>(wheel)] == 0; }
};

struct TieRodCounters {
  std::uint64_t syncs_sent = 0;
  std::uint64_t nmt_starts_sent = 0;
  std::uint64_t pdos = 0;
  std::uint64_t saturated_words = 0;
  std::uint64_t heartbeat_losses = 0;
  std::uint64_t guard_errors = 0;    // guarding reply without the toggle flipping
  std::uint64_t emergencies = 0;
  std::uint64_t boot_ups = 0;
  std::uint64_t short_pdos = 0;
};

class TieRodChannel {
 public:
  explicit TieRodChannel(const TieRodChannelConfig& config);

  // Master duties due at `now_ns`: NMT start (at start-up and after a boot-up or a lost
  // node), SYNC every period, a guarding RTR when guarding is on. Writes at most 3 frames
  // to `out` and returns how many. noexcept.
  std::size_t tick(std::int64_t now_ns, Frame* out, std::size_t capacity) noexcept;

  // Consume a received frame of this node (others are ignored). Returns true when a new
  // tie-rod sample was produced (latest()). A SYNC seen on the bus (loopback or a log)
  // sets the time stamp used for the next PDO.
  bool on_frame(const Frame& frame) noexcept;

  // Where the ECU drives the amplifiers itself (no DI feedback): the commanded state,
  // and the RxPDO1 frame that commands it (DO bit = 1 means reset).
  void set_amplifier_measuring(bool fl, bool fr, std::int64_t now_ns) noexcept;
  Frame make_amplifier_command(bool reset_fl, bool reset_fr) const noexcept;

  const TieRodSample& latest() const noexcept { return latest_; }
  NmtState node_state() const noexcept { return node_state_; }
  bool node_lost(std::int64_t now_ns) const noexcept;
  bool pdo_stale(std::int64_t now_ns) const noexcept;
  const TieRodCounters& counters() const noexcept { return counters_; }

 private:
  void amplifier_state(int wheel, bool measuring, std::int64_t t_ns) noexcept;

  TieRodChannelConfig config_;
  TieRodSample latest_;
  TieRodCounters counters_;
  NmtState node_state_ = NmtState::unknown;
  bool start_pending_ = true;
  bool lost_reported_ = false;
  std::int64_t next_sync_ns_ = INT64_MIN;
  std::int64_t next_guard_ns_ = INT64_MIN;
  std::int64_t last_sync_ns_ = INT64_MIN;
  std::int64_t last_heartbeat_ns_ = INT64_MIN;
  std::int64_t last_pdo_ns_ = INT64_MIN;
  std::int64_t started_ns_ = INT64_MIN;
  int last_toggle_ = -1;
  std::array<bool, 2> measuring_{{true, true}};
  std::array<std::int64_t, 2> measure_since_ns_{{INT64_MIN, INT64_MIN}};
};

}  // namespace tyrefric::can
