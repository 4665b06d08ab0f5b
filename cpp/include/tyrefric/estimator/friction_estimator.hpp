#pragma once
// The friction estimator (METHOD.md 2-6): per sample, from the physical signals of METHOD.md 1
// to each front tyre's friction state. step() is noexcept, allocates nothing and never returns
// NaN or infinity: what cannot be observed is flagged (estimator/flags.hpp) and the fused
// estimate holds with growing uncertainty.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/fusion.hpp"
#include "tyrefric/estimator/monitors/monitor_suite.hpp"
#include "tyrefric/estimator/wheel_inversion.hpp"
#include "tyrefric/estimator/zero_slip_trail_learner.hpp"
#include "tyrefric/geometry/corner_moments.hpp"
#include "tyrefric/tyre/contact_length.hpp"
#include "tyrefric/vehicle/steering.hpp"
#include "tyrefric/vehicle/wheel_load.hpp"
#include "tyrefric/vehicle/yaw_acceleration.hpp"

namespace tyrefric::estimator {

// The input signals, in the order of METHOD.md 1 (bit numbers of SensorSample::stale_signals).
enum class Signal : std::uint8_t {
  t, steering_wheel_angle, ay, yaw_rate, vx_sensor, vy_sensor, tie_rod_force_fl, tie_rod_force_fr,
  arm_angle_fl, arm_angle_fr, wheel_speed_fl, wheel_speed_fr, wheel_speed_rl, wheel_speed_rr,
};
inline constexpr std::size_t kSignalCount = 14;
inline constexpr std::uint32_t signal_bit(Signal s) noexcept { return 1u << static_cast<unsigned>(s); }
const char* to_string(Signal s) noexcept;

// One sample of the physical signals (SI, ISO 8855; METHOD.md 1) plus the hooks a supervision
// layer (CAN timeouts, sensor diagnostics) uses to mark signals stale.
struct SensorSample {
  double t = 0.0;                     // time stamp [s]
  double steering_wheel_angle = 0.0;  // [rad]
  double ay = 0.0;                    // lateral acceleration at the CG [m/s^2]
  double yaw_rate = 0.0;              // [rad/s]
  double vx_sensor = 0.0;             // optical sensor, longitudinal [m/s]
  double vy_sensor = 0.0;             // optical sensor, lateral [m/s]
  double tie_rod_force_fl = 0.0;      // tension > 0 [N]
  double tie_rod_force_fr = 0.0;      // tension > 0 [N]
  double arm_angle_fl = 0.0;          // bump > 0 [rad]
  double arm_angle_fr = 0.0;          // bump > 0 [rad]
  // Optional wheel speeds [rad/s]; NaN = not available. Accepted, not used by this estimator.
  double wheel_speed_fl = std::numeric_limits<double>::quiet_NaN();
  double wheel_speed_fr = std::numeric_limits<double>::quiet_NaN();
  double wheel_speed_rl = std::numeric_limits<double>::quiet_NaN();
  double wheel_speed_rr = std::numeric_limits<double>::quiet_NaN();
  // Optional drive (+) / brake (-) torque at the front axle [N m]; NaN = not available. Used only
  // by the longitudinal-slip monitor (the pure-lateral model is invalid under torque).
  double drive_torque = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t stale_signals = 0;             // bit signal_bit(s) set: signal s is stale
  std::array<double, kSignalCount> age_s{};    // age of each signal's value [s]; > timeout = stale
};

struct WheelState {
  double fz = 0.0;                        // wheel load [N]
  double fy = 0.0;                        // lateral force (bicycle model, split by load) [N]
  double mz_total = 0.0;                  // M_tot about the steering axis from the tie rod [N m]
  double mz_caster = 0.0;                 // M_caster [N m]
  double mz_vertical = 0.0;               // Fz moment at C (0 unless enabled) [N m]
  double mz_pneumatic = 0.0;              // M_pneu = M_tot - M_caster (- M_vertical) [N m]
  double mz_tyre = 0.0;                   // Mz = M_pneu / e_z [N m]
  double half_contact_length = 0.0;       // a used by the inversion [m]
  double trail = 0.0;                     // t = -Mz/Fy [m]
  double adhesion_fraction = 0.0;         // lambda [-]
  double transition_point = 0.0;          // x_t [m]
  double mu_used = 0.0;                   // |Fy|/Fz [-]
  double mu_potential_mz = 0.0;           // per sample, Mz route [-]
  double mu_potential_fy = 0.0;           // per sample, Fy route [-]
  double mu_potential_sample_std = 0.0;   // per-sample sigma [-]
  double mu_potential = 0.0;              // fused [-]
  double mu_potential_std = 0.0;          // fused sigma [-]
  double time_since_update = 0.0;         // since the fused estimate last took a sample [s]
  double mu_available = 0.0;              // fused mu_potential - mu_used [-]
  double mu_potential_lower = 0.0;        // this sample's lower bound on mu: mu_used - k sigma, >= 0 [-]
  double slip_angle = 0.0;                // this wheel's own slip angle alpha_i [rad]
  double lateral_force_share = 0.0;       // Fy_i / Fy_F used for this wheel [-]
  double caster = 0.0;                    // [rad]
  double kingpin = 0.0;                   // [rad]
  double tie_rod_lever_arm = 0.0;         // [m]
  double zero_slip_trail_learned = 0.0;   // learned t0 at this load, 0 = none [m]
  std::uint32_t flags = 0;                // Flag bits
};

struct VehicleState {
  double steering_angle = 0.0;    // delta [rad]
  double vx = 0.0;                // CG [m/s]
  double vy = 0.0;                // CG [m/s]
  double sideslip_angle = 0.0;    // beta [rad]
  double slip_angle_front = 0.0;  // alpha_F [rad]
  double slip_angle_rear = 0.0;   // alpha_R [rad]
  double fy_front = 0.0;          // Fy_F [N]
  double fy_rear = 0.0;           // Fy_R [N]
  double yaw_acceleration = 0.0;  // r_dot [rad/s^2]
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

 private:
  struct Wheel {
    geometry::CornerKinematics kinematics;
    FrictionFusion fusion;
    ZeroSlipTrailLearner learner;
  };
  // One wheel's sample up to the inversion; the fusion runs after the left/right monitor has seen
  // both wheels (its flags can still block either).
  struct WheelStage {
    geometry::CornerMoments moments;
    WheelInversionResult inversion;
    double half_length = 0.0, learned_t0 = 0.0;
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
  bool trusted_[2] = {false, false};   // each wheel's last fused estimate was valid
  double delta_ = 0.0;       // this sample's wheel steer angle [rad]
};

}  // namespace tyrefric::estimator
