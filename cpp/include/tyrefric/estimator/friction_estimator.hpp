#pragma once
// The friction estimator (docs/method.md 2-6): per sample, from the physical signals of docs/method.md 1
// to each front tyre's friction state. step() is noexcept, allocates nothing and never returns
// NaN or infinity: what cannot be observed is flagged (estimator/flags.hpp) and the fused
// estimate holds with growing uncertainty.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/fusion.hpp"
#include "tyrefric/estimator/moment_jump.hpp"
#include "tyrefric/estimator/monitors/monitor_suite.hpp"
#include "tyrefric/estimator/schema.hpp"
#include "tyrefric/estimator/wheel_inversion.hpp"
#include "tyrefric/estimator/zero_slip_trail_learner.hpp"
#include "tyrefric/geometry/corner_moments.hpp"
#include "tyrefric/tyre/contact_length.hpp"
#include "tyrefric/vehicle/steering.hpp"
#include "tyrefric/vehicle/wheel_load.hpp"
#include "tyrefric/vehicle/yaw_acceleration.hpp"

namespace tyrefric::estimator {

// The input signals (estimator/schema.hpp, TYREFRIC_INPUT_SIGNALS), in the bit order of
// SensorSample::stale_signals.
enum class Signal : std::uint8_t {
#define TYREFRIC_X(name, presence, unit, doc) name,
  TYREFRIC_INPUT_SIGNALS(TYREFRIC_X)
#undef TYREFRIC_X
};
inline constexpr std::size_t kSignalCount = 0
#define TYREFRIC_X(name, presence, unit, doc) +1
    TYREFRIC_INPUT_SIGNALS(TYREFRIC_X)
#undef TYREFRIC_X
    ;
static_assert(kSignalCount <= 32, "stale_signals is a 32-bit mask");
inline constexpr std::uint32_t signal_bit(Signal s) noexcept { return 1u << static_cast<unsigned>(s); }
const char* to_string(Signal s) noexcept;

namespace detail {
// Default of an input field: required inputs 0, optional ones NaN (= not available).
inline constexpr double kInputDefault_required = 0.0;
inline constexpr double kInputDefault_optional = std::numeric_limits<double>::quiet_NaN();
}  // namespace detail

// One sample of the physical signals (SI, ISO 8855; docs/method.md 1; one field per row of
// TYREFRIC_INPUT_SIGNALS: t [s], steering_wheel_angle [rad], ay [m/s^2], yaw_rate [rad/s],
// vx_sensor/vy_sensor [m/s], tie_rod_force_fl/fr [N, tension > 0], arm_angle_fl/fr [rad, bump > 0],
// optional wheel_speed_* [rad/s] and drive_torque [N m], NaN = not available) plus the hooks a
// supervision layer (CAN timeouts, sensor diagnostics) uses to mark signals stale.
struct SensorSample {
#define TYREFRIC_X(name, presence, unit, doc) double name = detail::kInputDefault_##presence;
  TYREFRIC_INPUT_SIGNALS(TYREFRIC_X)
#undef TYREFRIC_X
  std::uint32_t stale_signals = 0;             // bit signal_bit(s) set: signal s is stale
  std::array<double, kSignalCount> age_s{};    // age of each signal's value [s]; > timeout = stale
};

// One front wheel's friction state: one field per row of TYREFRIC_WHEEL_OUTPUTS (units and
// meaning there), plus the flag word.
struct WheelState {
#define TYREFRIC_X(name, unit, can_signal, doc) double name = 0.0;
  TYREFRIC_WHEEL_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
  std::uint32_t flags = 0;                // Flag bits
};

// Vehicle-level state: one field per row of TYREFRIC_VEHICLE_OUTPUTS.
struct VehicleState {
#define TYREFRIC_X(name, unit, doc) double name = 0.0;
  TYREFRIC_VEHICLE_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
  std::uint32_t flags = 0;        // vehicle-level Flag bits (low_speed, stale_input, input_out_of_range)
};

struct FrictionState {
  double t = 0.0;
  VehicleState vehicle;
  WheelState fl, fr;
};

class FrictionEstimator {
 public:
  // Builds everything from a validated configuration (throws std::invalid_argument / ConfigError).
  explicit FrictionEstimator(const EstimatorConfig& config);

  FrictionState step(const SensorSample& sample) noexcept;
  void reset() noexcept;

  const EstimatorConfig& config() const noexcept { return config_; }
  // The flags that make the fused estimate "unknown" with this configuration: kFaultFlags plus
  // the left/right verdicts configured to block.
  std::uint32_t fault_flags() const noexcept { return fault_flags_; }

 private:
  struct Wheel {
    Wheel(const EstimatorConfig& config, geometry::Side side);  // the state of one front wheel
    geometry::CornerKinematics kinematics;
    FrictionFusion fusion;
    ZeroSlipTrailLearner learner;
    MomentJumpDetector moment_jump;
  };
  // One wheel's sample up to the inversion; the fusion runs after the left/right monitor has seen
  // both wheels (its flags can still block either).
  struct WheelStage {
    geometry::CornerMoments moments;
    WheelInversionResult inversion;
    double half_length = 0.0, learned_t0 = 0.0;
    double mirror = 1.0;  // -1 on the right: a calibrated table describes the left tyre
    std::uint32_t flags = 0;
  };
  WheelStage invert_wheel(Wheel& w, double tie_rod_force, double arm_angle, double fz, double fy,
                          std::uint32_t flags) noexcept;
  void fuse_wheel(Wheel& w, WheelStage& stage, double fz, double fy, double dt, WheelState& out) noexcept;

  EstimatorConfig config_;
  vehicle::SteeringModel steering_;
  std::optional<vehicle::WheelLoadTable> load_table_;
  tyre::ContactLength contact_length_;
  WheelInversion inversion_;
  vehicle::YawAccelerationFilter yaw_filter_;
  std::array<Wheel, 2> wheels_;
  monitors::MonitorSuite monitors_;
  std::uint32_t blocking_flags_;  // kBlockingFlags, plus the left/right verdicts configured to block
  std::uint32_t fault_flags_;     // kFaultFlags, likewise
  double t_last_ = 0.0;
  bool started_ = false;
  double slip_front_ = 0.0;  // this sample's alpha_F, for the learner [rad]
  double slip_wheel_[2] = {0.0, 0.0};  // this sample's alpha_fl, alpha_fr [rad]
  double share_[2] = {0.5, 0.5};       // this sample's Fy_i / Fy_F [-]
  double fy_last_[2] = {0.0, 0.0};     // the last split's Fy_fl, Fy_fr [N]: their compliance steer
  bool trusted_[2] = {false, false};   // each wheel's last fused estimate was valid
  double delta_ = 0.0;       // this sample's wheel steer angle [rad]
};

}  // namespace tyrefric::estimator
