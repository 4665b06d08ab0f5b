// libFuzzer target: the configuration loader (estimator schema, [estimator.monitors] included).
// Invariants: any text either loads or throws std::invalid_argument (ConfigError) naming a key;
// nothing else escapes, nothing crashes. A configuration that loads builds a FrictionEstimator
// (or is refused by its constructor with std::invalid_argument) whose step() never returns a
// non-finite number on a few plausible samples.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "tyrefric/estimator/config.hpp"
#include "tyrefric/pipeline/config.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

using namespace tyrefric::estimator;

namespace {
bool finite(const WheelState& w) {
  for (double v : {w.fz, w.fy, w.mz_total, w.mz_tyre, w.trail, w.adhesion_fraction, w.mu_used, w.mu_potential_mz,
                   w.mu_potential_fy, w.mu_potential, w.mu_potential_std, w.time_since_update, w.mu_available}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  EstimatorConfig config;
  try {
    config = tyrefric::pipeline::load_config_string(text, "fuzz.toml");  // [can] too
  } catch (const std::invalid_argument&) {
    return 0;  // ConfigError included
  }
  try {
    FrictionEstimator est(config);
    for (int k = 0; k < 20; ++k) {
      SensorSample s;
      s.t = 0.01 * k;
      s.steering_wheel_angle = 0.5;
      s.ay = 4.0;
      s.yaw_rate = 0.3;
      s.vx_sensor = 15.0;
      s.tie_rod_force_fl = 900.0 + k;
      s.tie_rod_force_fr = 1100.0 - k;
      s.arm_angle_fl = -0.05;
      s.arm_angle_fr = 0.05;
      const FrictionState st = est.step(s);
      if (!finite(st.fl) || !finite(st.fr)) __builtin_trap();
    }
  } catch (const std::invalid_argument&) {
    return 0;  // a construction-time refusal is allowed, but it must be this exception
  }
  return 0;
}
