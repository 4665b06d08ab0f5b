#pragma once
// Signal supervision: from decoded CAN signals to numbered physical channels. A mapping
// (the `[can]` section of the config, parsed by can_config) says which bus, message and
// signal feeds each channel, in which unit, with which latency; per channel the supervisor
// keeps the latest value (SI), its age in ns and a quality word (stale, saturated, counter
// gap, checksum failure, kernel drop, bus-off window, invalid), with hysteresis: a fault
// sets its bit at once, the bit clears only after `recovery_frames` consecutive good frames.
// Two channels may come through the CANopen tie-rod channel instead.
// It knows nothing of the estimator: what each channel means (channel i = the estimator's
// input signal i) is the pipeline's business (pipeline/config.hpp, pipeline/can_estimator.hpp).
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "tyrefric/can/bus_state.hpp"
#include "tyrefric/can/canopen.hpp"
#include "tyrefric/can/checksum.hpp"
#include "tyrefric/can/dbc.hpp"
#include "tyrefric/can/decoder.hpp"
#include "tyrefric/can/frame.hpp"
#include "tyrefric/can/socketcan_reader.hpp"

namespace tyrefric::can {

// Channels are numbered 0..kMaxChannels-1 (bit c of SupervisedSample::stale_signals);
// CanConfig::channel_names names them for messages.
inline constexpr std::size_t kMaxChannels = 32;

// Quality bits (per input).
namespace quality {
inline constexpr std::uint16_t stale = 0x0001;             // older than its timeout (or never received)
inline constexpr std::uint16_t saturated = 0x0002;         // at the DBC's min/max, or a saturation code
inline constexpr std::uint16_t counter_gap = 0x0004;       // rolling counter skipped or repeated
inline constexpr std::uint16_t checksum_failure = 0x0008;  // checksum did not match: value not taken
inline constexpr std::uint16_t kernel_drop = 0x0010;       // frames dropped on this bus recently
inline constexpr std::uint16_t bus_off = 0x0020;           // bus was off recently
inline constexpr std::uint16_t invalid = 0x0040;           // the source says invalid (amplifier reset, node lost, ...)
inline constexpr std::uint16_t never_received = 0x0080;
inline constexpr std::uint16_t link_down = 0x0100;         // the bus' interface is down or gone (live)
}  // namespace quality

struct BusConfig {
  std::string name;       // "vehicle", "optical", "tie_rod", ...
  std::vector<std::string> dbc_paths;  // resolved DBC paths; several are merged (ids must not clash)
  std::string interface;  // SocketCAN interface / interface name in logs
  bool dbc_strict = true;  // false: DBCs read like cantools strict=False (overrunning signals kept)
  bool fd = false;         // receive CAN FD frames live (CAN_RAW_FD_FRAMES)
};

struct SignalMapping {
  std::size_t channel = 0;          // which channel this signal feeds
  std::string name;                 // the channel's name, for messages (can.signals.<name>)
  std::size_t bus = 0;              // index into CanConfig::buses
  std::string message;
  std::string signal;
  double unit_factor = 1.0;         // DBC unit → SI
  double gain = 1.0;                // applied after the unit conversion [SI per SI]
  double bias = 0.0;                // added last [SI]
  std::int64_t timeout_ns = 100000000;
  std::int64_t latency_ns = 0;      // sample time = frame time − latency
  std::string sign_signal;          // optional 1-bit sign of a magnitude signal (VW: 1 = negative)
  std::string counter;              // optional rolling-counter signal of the same message
  std::string checksum;             // optional checksum signal (whole byte)
  ChecksumSpec checksum_spec;       // its kind (and E2E Data IDs), see can/checksum.hpp
  std::string valid_signal;         // optional 1 = valid flag of the same message
};

struct TieRodConfig {
  bool enabled = false;
  std::size_t bus = 0;
  TieRodChannelConfig channel;
  std::array<std::size_t, 2> channels{{0, 0}};  // supervised channels of the FL / FR forces
  std::int64_t timeout_ns = 10000000;
  std::int64_t latency_ns = 0;
};

struct SupervisionConfig {
  unsigned recovery_frames = 3;                  // good frames before a fault bit clears
  std::int64_t kernel_drop_holdoff_ns = 100000000;  // kernel_drop window after a drop
  std::int64_t bus_off_holdoff_ns = 500000000;      // bus_off window after bus-off / restart
};

struct CanConfig {
  std::vector<std::string> channel_names;  // channel c's name (at most kMaxChannels)
  std::vector<BusConfig> buses;
  std::vector<SignalMapping> signals;
  TieRodConfig tie_rod;
  SupervisionConfig supervision;
  double estimator_rate_hz = 200.0;  // [can.estimator] rate_hz: sampling/estimator rate [Hz]
};

// The bus' DBCs merged into one database (throws for clashing ids or names).
Database load_bus_database(const BusConfig& bus);

// Unit names the mapping understands and their factor to SI ("deg" → π/180, "km/h" → 1/3.6,
// "rpm" → 2π/60, ...), including units as real DBCs write them ("Grad/sec", "°Grad",
// "U/min", "deg/sek"). Throws std::invalid_argument for an unknown unit.
double unit_to_si(const std::string& unit);

struct SupervisedSample {
  std::int64_t t_ns = 0;                            // the time the sample describes [ns]
  std::array<double, kMaxChannels> value{};         // latest value of each channel [SI]; 0 until received
  std::uint32_t mapped = 0;                         // bit c: channel c is fed by the configuration
  std::uint32_t stale_signals = 0;                  // bit c: quality[c] != 0
  std::array<std::uint16_t, kMaxChannels> quality{};
  std::array<std::int64_t, kMaxChannels> age_ns{};  // now − sample time of the value [ns]
};

struct SupervisorCounters {
  std::uint64_t frames = 0;
  std::uint64_t decode_errors = 0;     // too short / unknown multiplexer on a mapped message
  std::uint64_t unknown_ids = 0;
  std::uint64_t counter_gaps = 0;
  std::uint64_t checksum_failures = 0;
  std::uint64_t time_reversals = 0;    // a frame older than the previous one on its bus
  std::uint64_t local_frames = 0;      // sent by this host (Frame::local): never decoded as inputs
};

class SignalSupervisor {
 public:
  explicit SignalSupervisor(const CanConfig& config);  // loads the DBCs, builds the plans
  ~SignalSupervisor();

  // Feed one received frame (frame.bus = index into config.buses). noexcept, no allocation.
  // A frame this host sent (Frame::local: our own SYNC, estimates sent on an input bus) is
  // not another node's data: it is counted and never decoded; only the tie-rod channel
  // takes our own SYNC's stamp (the bus' time of the SYNC that latches the next PDO).
  void on_frame(const Frame& frame) noexcept;
  // The live reader's link state of `bus` (BusHealth::link). While it is not up, the
  // bus' inputs carry quality::link_down; when it comes back up, the bus was restarted
  // outside the error-frame protocol (ip link set down/up, a re-created interface), so its
  // bus-state model restarts (BusStateModel::restart) and the inputs recover like after
  // any fault (recovery_frames good frames).
  void on_link(std::size_t bus, LinkState link, std::int64_t now_ns) noexcept;
  // `dropped` frames were lost on `bus` (SO_RXQ_OVFL delta or a DROPCOUNT line).
  void on_kernel_drops(std::size_t bus, std::uint64_t dropped, std::int64_t now_ns) noexcept;
  // CANopen master duties (NMT/SYNC) due now; see TieRodChannel::tick.
  std::size_t tick(std::int64_t now_ns, Frame* out, std::size_t capacity) noexcept;

  // The inputs as of `now_ns`, with ages and quality. Updates the stale hysteresis.
  SupervisedSample sample(std::int64_t now_ns) noexcept;

  const CanConfig& config() const noexcept { return config_; }
  const SupervisorCounters& counters() const noexcept { return counters_; }
  const BusStateModel& bus_state(std::size_t bus) const noexcept;
  const TieRodChannel* tie_rod() const noexcept { return tie_rod_.get(); }
  // Interface names → bus index (for readers that see names), -1 if unknown.
  int bus_index(const std::string& interface) const noexcept;
  // The kernel receive filters each bus needs (ids of mapped messages, CANopen ids).
  // Pass them as SocketCanOptions::filters (one entry per bus, in bus order).
  std::vector<std::vector<IdFilter>> needed_ids() const;

 private:
  struct Plan;
  struct State;
  void accept(std::size_t input, double value, std::int64_t t_ns, std::uint16_t faults) noexcept;

  CanConfig config_;
  std::vector<Decoder> decoders_;
  std::unique_ptr<Plan> plan_;
  std::unique_ptr<State> state_;
  std::unique_ptr<TieRodChannel> tie_rod_;
  SupervisorCounters counters_;
};

}  // namespace tyrefric::can
