#pragma once
// A hand-made candump log of the bundled buses (interfaces as in golf_mk5_variant.toml:
// vehicle = can0, optical = can1, tie_rod = can2) with known raw values, converted by hand:
//   SAS_SteeringWheel 0x086: angle raw 100 (64 00)        -> 10.0 deg = 0.174533 rad
//   ESC_Dynamics 0x101:      ay raw 2500 (C4 09)          -> 2.5 m/s^2
//                            yaw raw 1000 (E8 03)         -> 10 deg/s = 0.174533 rad/s
//   ESC_WheelSpeeds 0x102:   all four 13-bit Motorola fields raw 4000 = 0b0111110100000:
//                            FL byte0 7..0 + byte1 7..3, FR byte1 2..0 + byte2 + byte3 7..6,
//                            RL byte3 5..0 + byte4 7..1, RR byte4 0 + byte5 + byte6 7..4
//                            -> 7D 03 E8 1F 40 FA (cantools agrees) -> 1000 rpm = 104.7198 rad/s
//   S350_Velocity 0x7E0:     Vel_X raw 7200 (20 1C)       -> 72 km/h = 20 m/s
//                            Vel_Y raw -360 (98 FE)       -> -3.6 km/h = -1 m/s
//   ArmAngle_ADC 0x310:      FL raw 200 (C8 00) -> 0.1 V, FR raw -200 (38 FF) -> -0.1 V;
//                            x (pi/180)/0.08 V/deg -> +-1.25 deg = +-0.0218166 rad; CRC-8 in byte 7
//   CANopen node 1:          heartbeat 0x701 = 05 (operational), TxPDO1 0x181 = 03 (both
//                            amplifiers in measure), SYNC 0x080 every 2 ms, TxPDO2 0x281
//                            0.2 ms after it: AI1 raw 0x1000 = 1.25 V, AI2 raw 0xF000 = -1.25 V
//                            -> x 1000 N/V (2300 pC/V / 2.3 pC/N) = +-1250 N
// Rolling counters advance per frame, XOR checksums are computed per frame below.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "tyrefric/can/signal_supervisor.hpp"

namespace tyrefric::testing {

inline constexpr std::int64_t kLogStartNs = 1700000000LL * 1000000000LL;
inline constexpr double kPi = 3.14159265358979323846;

struct LogLine {
  std::int64_t t_ns;
  std::string text;  // "can0 101#..."
};

inline std::string hex(const std::vector<std::uint8_t>& bytes) {
  std::string s;
  char b[4];
  for (auto x : bytes) {
    std::snprintf(b, sizeof b, "%02X", x);
    s += b;
  }
  return s;
}

inline std::uint8_t xor_of(const std::vector<std::uint8_t>& d, std::size_t n) {
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < n; ++i) x ^= d[i];
  return x;
}

// Which streams are present at time t (ms since start); default all.
struct LogPlan {
  double duration_s = 1.0;
  std::function<bool(const char* stream, double t_s)> present = [](const char*, double) { return true; };
};

inline std::vector<LogLine> handmade_lines(const LogPlan& plan) {
  std::vector<LogLine> lines;
  const auto ms = [](double t) { return kLogStartNs + static_cast<std::int64_t>(t * 1e6 + 0.5); };
  const auto add = [&](double t_ms, const char* stream, const std::string& text) {
    if (plan.present(stream, t_ms * 1e-3)) lines.push_back({ms(t_ms), text});
  };
  const int total_ms = static_cast<int>(plan.duration_s * 1000.0);
  int sas = 0, dyn = 0, ws = 0, adc = 0;
  for (int t = 0; t < total_ms; ++t) {
    if (t % 10 == 0) {
      std::vector<std::uint8_t> d = {0x64, 0x00, 0, 0, 0, 0, static_cast<std::uint8_t>(sas++ & 0xF), 0};
      d[7] = xor_of(d, 7);
      add(t + 0.1, "sas", "can0 086#" + hex(d));
      std::vector<std::uint8_t> e = {0xC4, 0x09, 0xE8, 0x03, 0, 0, static_cast<std::uint8_t>(dyn++ & 0xF), 0};
      e[7] = xor_of(e, 7);
      add(t + 0.3, "dyn", "can0 101#" + hex(e));
    }
    if (t % 20 == 0) {
      std::vector<std::uint8_t> w = {0x7D, 0x03, 0xE8, 0x1F, 0x40, 0xFA, static_cast<std::uint8_t>(ws++ & 0xF), 0};
      w[7] = xor_of(w, 7);
      add(t + 0.5, "ws", "can0 102#" + hex(w));
    }
    if (t % 4 == 0) add(t + 0.7, "s350", "can1 7E0#201C98FE00000000");
    if (t % 5 == 0) {
      std::vector<std::uint8_t> a = {0xC8, 0x00, 0x38, 0xFF, static_cast<std::uint8_t>(adc++ & 0xFF), 0, 0, 0};
      a[7] = can::compute_checksum(can::ChecksumKind::crc8_sae_j1850, a.data(), 8, 7);
      add(t + 0.9, "adc", "can2 310#" + hex(a));
    }
    if (t % 100 == 0) add(t + 0.05, "canopen", "can2 701#05");
    if (t % 10 == 0) add(t + 0.06, "canopen", "can2 181#03");
    if (t % 2 == 0) {
      add(t + 0.0, "canopen", "can2 080#");
      add(t + 0.2, "canopen", "can2 281#001000F000000000");
    }
  }
  std::stable_sort(lines.begin(), lines.end(), [](const LogLine& a, const LogLine& b) { return a.t_ns < b.t_ns; });
  return lines;
}

inline std::string format_line(const LogLine& l) {
  char b[64];
  std::snprintf(b, sizeof b, "(%lld.%06lld) ", static_cast<long long>(l.t_ns / 1000000000),
                static_cast<long long>((l.t_ns % 1000000000) / 1000));
  return b + l.text + "\n";
}

inline void write_log(const std::string& path, const std::vector<LogLine>& lines) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  for (const auto& l : lines) std::fputs(format_line(l).c_str(), f);
  std::fclose(f);
}

}  // namespace tyrefric::testing
