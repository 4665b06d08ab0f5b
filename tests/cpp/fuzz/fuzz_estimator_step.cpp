// libFuzzer target: FrictionEstimator::step fed raw bytes as samples, on the bundled reference
// car. The first byte picks the decoding: even = each field is 8 raw bytes reinterpreted as a
// double (NaN, inf, denormals, huge values), odd = each field is an int16 scaled to a physical
// range (time advancing by up to +/-50 ms per sample, so backwards and repeated stamps too), which
// reaches the estimator's working regions. Invariants: no crash, no non-finite output, no flag
// bit outside the defined ones.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "tyrefric/estimator/columns.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

using namespace tyrefric::estimator;

namespace {

constexpr int kFields = 16;  // t, SWA, ay, r, vx, vy, F_fl, F_fr, phi_fl, phi_fr, 4 wheel speeds, torque, stale

std::uint32_t defined_flags() {
  std::uint32_t all = 0;
  for (Flag f : kAllFlags) all |= bit(f);
  return all;
}

FrictionEstimator& estimator() {
  static FrictionEstimator est(load_config(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml"));
  return est;
}

// Every real output column of the schema (estimator/columns.hpp) is finite.
bool finite(const FrictionState& st) {
  for (const auto& c : kOutputColumns) {
    if (!std::isfinite(c.value(st))) return false;
  }
  return true;
}

void assign(SensorSample& s, const double v[kFields], std::uint32_t stale) {
  s.steering_wheel_angle = v[1];
  s.ay = v[2];
  s.yaw_rate = v[3];
  s.vx_sensor = v[4];
  s.vy_sensor = v[5];
  s.tie_rod_force_fl = v[6];
  s.tie_rod_force_fr = v[7];
  s.arm_angle_fl = v[8];
  s.arm_angle_fr = v[9];
  s.wheel_speed_fl = v[10];
  s.wheel_speed_fr = v[11];
  s.wheel_speed_rl = v[12];
  s.wheel_speed_rr = v[13];
  s.drive_torque = v[14];
  s.stale_signals = stale;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::uint32_t kDefined = defined_flags();
  if (size < 1) return 0;
  FrictionEstimator& est = estimator();
  est.reset();
  const bool scaled = (data[0] & 1u) != 0;
  ++data;
  --size;
  // Physical ranges of the scaled decoding (full int16 scale).
  static const double kScale[kFields] = {0.05, 8.0, 15.0, 1.5, 60.0, 10.0, 12000.0, 12000.0,
                                         0.8,  0.8, 300.0, 300.0, 300.0, 300.0, 2000.0, 0.0};
  const std::size_t record = scaled ? kFields * 2 : kFields * 8;
  double t = 0.0;
  for (std::size_t off = 0; off + record <= size; off += record) {
    double v[kFields];
    std::uint32_t stale = 0;
    SensorSample s;
    if (scaled) {
      for (int i = 0; i < kFields; ++i) {
        std::int16_t raw;
        std::memcpy(&raw, data + off + 2 * i, 2);
        v[i] = raw / 32767.0 * kScale[i];
        if (i == kFields - 1) stale = static_cast<std::uint16_t>(raw) & 0x3fffu;
      }
      t += v[0];
      s.t = t;
      for (std::size_t i = 0; i < kSignalCount; ++i) s.age_s[i] = 0.0;
    } else {
      std::memcpy(v, data + off, sizeof v);
      std::memcpy(&stale, data + off + 8 * (kFields - 1), sizeof stale);
      s.t = v[0];
      for (std::size_t i = 0; i < kSignalCount; ++i) s.age_s[i] = (stale >> i) & 1u ? v[15] : 0.0;
    }
    assign(s, v, stale);
    const FrictionState st = est.step(s);
    if (!finite(st)) __builtin_trap();
    if ((st.fl.flags | st.fr.flags | st.vehicle.flags) & ~kDefined) __builtin_trap();
  }
  return 0;
}
