// Signal supervision and the [can] config: values in SI (hand-converted in each test),
// ages, quality bits with hysteresis, CANopen tie-rod forces, key-path errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "can/can_config.hpp"
#include "tyrefric/can/signal_supervisor.hpp"
#include "tyrefric/estimator/columns.hpp"
#include "tyrefric/pipeline/config.hpp"

using namespace tyrefric::can;
using In = tyrefric::estimator::Signal;  // the estimator input a channel carries

namespace {

constexpr std::int64_t kMs = 1000000;
const std::string kDbcDir = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc";

const char* const kConfig = R"(
[supervision]
recovery_frames = 3
kernel_drop_holdoff_s = 0.1
bus_off_holdoff_s = 0.5

[buses.vehicle]
dbc = "vehicle_esc.dbc"
interface = "can0"

[buses.tie_rod]
dbc = ["bk5150_canopen.dbc", "arm_angle_adc.dbc"]
interface = "can2"

[tie_rod]
bus = "tie_rod"
node_id = 1
sync_rate_hz = 500.0
timeout_s = 0.01

[signals.yaw_rate]
bus = "vehicle"
message = "ESC_Dynamics"
signal = "YawRate"
timeout_s = 0.05
latency_s = 0.005
counter = "DYN_Counter"
checksum = "DYN_Checksum"
checksum_kind = "xor8"

[signals.ay]
bus = "vehicle"
message = "ESC_Dynamics"
signal = "LateralAcceleration"
timeout_s = 0.05

[signals.arm_angle_fl]
bus = "tie_rod"
message = "ArmAngle_ADC"
signal = "ArmAngle_Udiff_FL"
gain = 0.5
bias = 0.01
checksum = "ADC_Checksum"
checksum_kind = "crc8_sae_j1850"
)";

// The channels of these tests are the estimator's inputs, as the pipeline names them.
constexpr std::size_t ch(In s) { return static_cast<std::size_t>(s); }

CanConfig parse(const std::string& text, std::array<double, 2> sensitivity = {{1000.0, 1000.0}}) {
  const auto table = tyrefric::config::parse_string(text, "test.toml");
  CanConfigContext ctx;
  ctx.dbc_directory = kDbcDir;
  for (const auto& in : tyrefric::estimator::kInputSignals) ctx.channel_names.emplace_back(in.signal == In::t ? "" : in.name);
  ctx.tie_rod_channels = {ch(In::tie_rod_force_fl), ch(In::tie_rod_force_fr)};
  ctx.tie_rod_sensitivity_n_per_v = sensitivity;
  return parse_can_config(table, ctx);
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

// ESC_Dynamics: ay 0|16 (0.001), yaw 16|16 (0.01 deg/s), ax 32|16, counter 48|4, checksum byte 7 = XOR 0..6.
Frame esc_dynamics(std::int64_t t_ns, std::int16_t ay_raw, std::int16_t yaw_raw, int counter, bool good_checksum = true) {
  Frame f;
  f.id = 0x101;
  f.length = 8;
  f.t_ns = t_ns;
  f.bus = 1;  // buses sorted by name: tie_rod = 0, vehicle = 1
  f.data[0] = static_cast<std::uint8_t>(ay_raw & 0xFF), f.data[1] = static_cast<std::uint8_t>((ay_raw >> 8) & 0xFF);
  f.data[2] = static_cast<std::uint8_t>(yaw_raw & 0xFF), f.data[3] = static_cast<std::uint8_t>((yaw_raw >> 8) & 0xFF);
  f.data[6] = static_cast<std::uint8_t>(counter & 0xF);
  std::uint8_t x = 0;
  for (int k = 0; k < 7; ++k) x ^= f.data[k];
  f.data[7] = good_checksum ? x : static_cast<std::uint8_t>(x ^ 0x5A);
  return f;
}

}  // namespace

TEST(Checksum, Xor8AndCrc8SaeJ1850) {
  const std::uint8_t data[8] = {0x01, 0x02, 0x04, 0x08, 0x10, 0x20, 0x40, 0x00};
  EXPECT_EQ(compute_checksum(ChecksumKind::xor8, data, 8, 7), 0x7F);
  // SAE J1850 CRC-8 check value: "123456789" -> 0x4B.
  const std::uint8_t digits[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(compute_checksum(ChecksumKind::crc8_sae_j1850, digits, 9, 99), 0x4B);
}

TEST(CanConfig, BundledCarConfigLoads) {
  const auto cfg = tyrefric::pipeline::load_config(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml", kDbcDir);
  ASSERT_TRUE(cfg.can.has_value());
  const CanConfig& c = *cfg.can;
  EXPECT_EQ(c.buses.size(), 3u);
  EXPECT_EQ(c.signals.size(), 11u);
  EXPECT_TRUE(c.tie_rod.enabled);
  EXPECT_EQ(c.tie_rod.channel.sync_period_ns, 2 * kMs);
  EXPECT_DOUBLE_EQ(c.tie_rod.channel.sensitivity_n_per_v[0], 1000.0);  // sensors.tie_rod
  SignalSupervisor sup(c);
  const auto ids = sup.needed_ids();
  ASSERT_EQ(ids.size(), 3u);
  // Bus indices follow the sorted names: optical, tie_rod, vehicle.
  EXPECT_EQ(sup.bus_index("optical"), 0);
  EXPECT_EQ(sup.bus_index("can2"), 1);
  EXPECT_EQ(sup.bus_index("vehicle"), 2);
  EXPECT_EQ(ids[2].size(), 3u);  // SAS, ESC_Dynamics, wheel speeds
  EXPECT_EQ(ids[0].size(), 1u);  // S350_Velocity
  EXPECT_EQ(ids[1].size(), 6u);  // ArmAngle_ADC + SYNC, EMCY, TxPDO1, TxPDO2, heartbeat
}

TEST(SignalSupervisor, ValuesInSiWithAgeAndLatency) {
  SignalSupervisor sup(parse(kConfig));
  // yaw raw 1000 -> 10 deg/s -> 10*pi/180 rad/s; ay raw -2500 -> -2.5 m/s^2.
  sup.on_frame(esc_dynamics(100 * kMs, -2500, 1000, 0));
  const SupervisedSample s = sup.sample(110 * kMs);
  EXPECT_NEAR(s.value[ch(In::yaw_rate)], 10.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.value[ch(In::ay)], -2.5);
  EXPECT_EQ(s.age_ns[ch(In::yaw_rate)], 15 * kMs);  // 10 ms + 5 ms latency
  EXPECT_EQ(s.age_ns[ch(In::ay)], 10 * kMs);
  EXPECT_EQ(s.quality[ch(In::yaw_rate)], 0);
  // Unmapped channels: not supervised, not marked mapped; mapped-but-silent ones flagged.
  EXPECT_FALSE(s.mapped & (1u << ch(In::wheel_speed_fl)));
  EXPECT_TRUE(s.mapped & (1u << ch(In::arm_angle_fl)));
  EXPECT_EQ(s.quality[ch(In::wheel_speed_fl)], 0);
  EXPECT_EQ(s.quality[ch(In::arm_angle_fl)], quality::never_received | quality::stale);
  const std::uint32_t expected_stale = (1u << ch(In::arm_angle_fl)) |
                                       (1u << ch(In::tie_rod_force_fl)) |
                                       (1u << ch(In::tie_rod_force_fr));
  EXPECT_EQ(s.stale_signals, expected_stale);
}

TEST(SignalSupervisor, StaleWithHysteresis) {
  SignalSupervisor sup(parse(kConfig));
  sup.on_frame(esc_dynamics(0, 0, 100, 0));
  const auto yaw = ch(In::yaw_rate);
  EXPECT_EQ(sup.sample(40 * kMs).quality[yaw], 0);                // age 45 ms < 50 ms
  EXPECT_EQ(sup.sample(60 * kMs).quality[yaw], quality::stale);   // age 65 ms
  sup.on_frame(esc_dynamics(61 * kMs, 0, 100, 1));
  EXPECT_EQ(sup.sample(62 * kMs).quality[yaw], quality::stale);   // one good frame is not enough
  sup.on_frame(esc_dynamics(71 * kMs, 0, 100, 2));
  EXPECT_EQ(sup.sample(72 * kMs).quality[yaw], quality::stale);
  sup.on_frame(esc_dynamics(81 * kMs, 0, 100, 3));
  EXPECT_EQ(sup.sample(82 * kMs).quality[yaw], 0);                // third good frame clears it
}

TEST(SignalSupervisor, ChecksumFailureKeepsOldValueAndCounterGap) {
  SignalSupervisor sup(parse(kConfig));
  const auto yaw = ch(In::yaw_rate);
  sup.on_frame(esc_dynamics(0, 0, 100, 0));
  sup.on_frame(esc_dynamics(10 * kMs, 0, 500, 1, false));
  SupervisedSample s = sup.sample(11 * kMs);
  EXPECT_EQ(s.quality[yaw], quality::checksum_failure);
  EXPECT_NEAR(s.value[ch(In::yaw_rate)], 1.0 * M_PI / 180.0, 1e-12);  // the value of the good frame
  EXPECT_EQ(s.age_ns[yaw], 16 * kMs);
  EXPECT_EQ(sup.counters().checksum_failures, 1u);
  // Counter 0 -> 5 (the bad frame's counter was not taken): a gap.
  sup.on_frame(esc_dynamics(20 * kMs, 0, 100, 5));
  s = sup.sample(21 * kMs);
  EXPECT_EQ(s.quality[yaw], quality::checksum_failure | quality::counter_gap);
  EXPECT_EQ(sup.counters().counter_gaps, 1u);
  // 4-bit counter wraps 15 -> 0 without a gap.
  for (int c = 6; c <= 15; ++c) sup.on_frame(esc_dynamics((20 + c) * kMs, 0, 100, c));
  sup.on_frame(esc_dynamics(40 * kMs, 0, 100, 0));
  EXPECT_EQ(sup.counters().counter_gaps, 1u);
  EXPECT_EQ(sup.sample(41 * kMs).quality[yaw], 0);
}

TEST(SignalSupervisor, SaturationAtDbcLimits) {
  SignalSupervisor sup(parse(kConfig));
  sup.on_frame(esc_dynamics(0, 32767, 0, 0));  // ay raw max = 32.767 = DBC maximum
  const SupervisedSample s = sup.sample(1 * kMs);
  EXPECT_EQ(s.quality[ch(In::ay)], quality::saturated);
  EXPECT_DOUBLE_EQ(s.value[ch(In::ay)], 32.767);
}

TEST(SignalSupervisor, KernelDropAndBusOffWindows) {
  SignalSupervisor sup(parse(kConfig));
  const auto yaw = ch(In::yaw_rate);
  for (int c = 0; c < 4; ++c) sup.on_frame(esc_dynamics(c * kMs, 0, 0, c));
  sup.on_kernel_drops(1, 3, 4 * kMs);
  EXPECT_TRUE(sup.sample(5 * kMs).quality[yaw] & quality::kernel_drop);
  for (int c = 4; c < 8; ++c) sup.on_frame(esc_dynamics(c * 10 * kMs, 0, 0, c));
  EXPECT_TRUE(sup.sample(71 * kMs).quality[yaw] & quality::kernel_drop);   // inside 100 ms window
  EXPECT_FALSE(sup.sample(105 * kMs).quality[yaw] & quality::kernel_drop);  // window over, 3 good frames seen
  Frame err;
  err.kind = FrameKind::error;
  err.length = 8;
  err.bus = 1;
  err.id = error_class::bus_off;
  err.t_ns = 106 * kMs;
  sup.on_frame(err);
  EXPECT_EQ(sup.bus_state(1).state(), BusState::bus_off);
  EXPECT_TRUE(sup.sample(107 * kMs).quality[yaw] & quality::bus_off);
  err.id = error_class::restarted;
  err.t_ns = 200 * kMs;
  sup.on_frame(err);
  EXPECT_TRUE(sup.sample(600 * kMs).quality[yaw] & quality::bus_off);   // 400 ms after restart < 500 ms
  EXPECT_FALSE(sup.sample(701 * kMs).quality[yaw] & quality::bus_off);
}

TEST(SignalSupervisor, ArmAngleGainBiasAndCrc) {
  SignalSupervisor sup(parse(kConfig));
  Frame f;
  f.id = 0x310;
  f.length = 8;
  f.bus = 0;
  f.t_ns = 5 * kMs;
  f.data[0] = 0xD0, f.data[1] = 0x07;  // 2000 * 0.0005 V = 1 V
  f.data[7] = compute_checksum(ChecksumKind::crc8_sae_j1850, f.data.data(), 8, 7);
  sup.on_frame(f);
  const SupervisedSample s = sup.sample(6 * kMs);
  EXPECT_DOUBLE_EQ(s.value[ch(In::arm_angle_fl)], 1.0 * 0.5 + 0.01);
  EXPECT_EQ(s.quality[ch(In::arm_angle_fl)], 0);
}

TEST(SignalSupervisor, TieRodForcesThroughCanOpen) {
  SignalSupervisor sup(parse(kConfig, {{2000.0, 1000.0}}));
  Frame out[4];
  const std::size_t n = sup.tick(0, out, 4);
  ASSERT_EQ(n, 2u);  // NMT start + SYNC, on the tie-rod bus
  EXPECT_EQ(out[0].bus, 0);
  Frame hb;
  hb.id = 0x701, hb.length = 1, hb.data[0] = 5, hb.bus = 0, hb.t_ns = 1 * kMs;
  sup.on_frame(hb);
  Frame sync = make_sync();
  sync.bus = 0, sync.t_ns = 2 * kMs;
  sup.on_frame(sync);
  Frame pdo;
  pdo.id = 0x281, pdo.length = 8, pdo.bus = 0, pdo.t_ns = 2 * kMs + 200000;
  pdo.data[0] = 0x00, pdo.data[1] = 0x20;  // 0x2000 = 2.5 V
  pdo.data[2] = 0x00, pdo.data[3] = 0x80;  // 0x8000 saturated
  sup.on_frame(pdo);
  const SupervisedSample s = sup.sample(3 * kMs);
  EXPECT_DOUBLE_EQ(s.value[ch(In::tie_rod_force_fl)], 2.5 * 2000.0);
  EXPECT_EQ(s.age_ns[ch(In::tie_rod_force_fl)], 1 * kMs);  // from the SYNC
  EXPECT_EQ(s.quality[ch(In::tie_rod_force_fl)], 0);
  EXPECT_EQ(s.quality[ch(In::tie_rod_force_fr)],
            quality::saturated | quality::invalid | quality::never_received | quality::stale);
}

TEST(CanConfig, ErrorsNameTheKeyPath) {
  const std::string base = "[buses.vehicle]\ndbc = \"vehicle_esc.dbc\"\n";
  EXPECT_EQ(error_of(base + "[signals.yaw]\nbus = \"vehicle\"\n"),
            "can.signals.yaw: unknown estimator input (expected one of steering_wheel_angle, ay, yaw_rate, vx_sensor, "
            "vy_sensor, tie_rod_force_fl, tie_rod_force_fr, arm_angle_fl, arm_angle_fr, wheel_speed_fl, "
            "wheel_speed_fr, wheel_speed_rl, wheel_speed_rr, drive_torque)");
  EXPECT_EQ(error_of(base + "[signals.ay]\nbus = \"body\"\nmessage = \"x\"\nsignal = \"y\"\n"),
            "can.signals.ay.bus: expected one of the buses in can.buses (vehicle), got \"body\"");
  EXPECT_EQ(error_of(base + "[signals.ay]\nbus = \"vehicle\"\nmessage = \"ESC_Dynamics\"\nsignal = \"Ay\"\n"),
            "can.signals.ay.signal: no signal \"Ay\" in message ESC_Dynamics of " + kDbcDir + "/vehicle_esc.dbc");
  EXPECT_EQ(error_of(base + "[signals.ay]\nbus = \"vehicle\"\nmessage = \"ESC_Dynamics\"\nsignal = \"LateralAcceleration\"\n"
                            "unit = \"furlong\"\n"),
            "can.signals.ay.unit: expected one of -, rad, rad/s, m/s, m/s^2, m/s2, m/s/s, N, V, s, deg, deg/s, km/h, kph, "
            "rpm, g, kN, mV, ms, %, a DBC spelling of them (Grad/sec, \u00B0Grad, U/min, ...; docs/can.md) or empty, "
            "got 'furlong'");
  EXPECT_EQ(error_of(base + "[signals.ay]\nbus = \"vehicle\"\nmessage = \"ESC_Dynamics\"\nsignal = \"LateralAcceleration\"\n"
                            "timeout = 1\n"),
            "can.signals.ay.timeout: unknown key");
  EXPECT_EQ(error_of(base + "[signals.ay]\nbus = \"vehicle\"\nmessage = \"ESC_Dynamics\"\nsignal = \"YawRate\"\n"
                            "checksum = \"DYN_Checksum\"\n"),
            "can.signals.ay.checksum_kind: required with checksum (xor8, crc8_sae_j1850, autosar_e2e_p1 or autosar_e2e_p2)");
  EXPECT_EQ(error_of("[buses.vehicle]\ndbc = \"nope.dbc\"\n"),
            "can.buses.vehicle.dbc: DBC '" + kDbcDir + "/nope.dbc': cannot open: No such file or directory");
  EXPECT_EQ(error_of("[buses]\n"), "can.buses: expected at least one bus, got an empty table");
  EXPECT_EQ(error_of(base + "bitrate = 5\n"), "can.buses.vehicle.bitrate: unknown key");
  EXPECT_EQ(error_of(base + "[tie_rod]\nbus = \"vehicle\"\nnode_id = 200\nsync_rate_hz = 100\n"),
            "can.tie_rod.node_id: expected 1..127, got 200");
}

TEST(CanConfig, TieRodSensitivityIsTheEstimatorsChain) {
  // One chain rule (sensors.tie_rod: amplifier pC/V over washer pC/N): the CANopen channel's
  // N/V is TieRodSensorConfig::newton_per_volt(), 2300 / 2.3 = 1000 N/V for the bundled car.
  const auto cfg = tyrefric::pipeline::load_config(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml", kDbcDir);
  ASSERT_TRUE(cfg.can.has_value());
  EXPECT_NEAR(cfg.tie_rod.newton_per_volt(), 2300.0 / 2.3, 1e-9);
  EXPECT_EQ(cfg.can->tie_rod.channel.sensitivity_n_per_v[0], cfg.tie_rod.newton_per_volt());
  EXPECT_EQ(cfg.can->tie_rod.channel.sensitivity_n_per_v[1], cfg.tie_rod.newton_per_volt());
  EXPECT_EQ(cfg.can->tie_rod.channels[0], ch(In::tie_rod_force_fl));
  EXPECT_EQ(cfg.can->tie_rod.channels[1], ch(In::tie_rod_force_fr));
}
