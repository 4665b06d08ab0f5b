#pragma once
// All plausibility monitors of one estimator, wired to its signals and mapped to the estimator's
// flags (estimator/flags.hpp). The estimator calls it twice per sample:
//  - before_inversion(): time base, input health, tie-rod chain (offset, clipping, reset), wheel
//    loads and longitudinal slip; returns per-wheel flags and the offset-compensated tie-rod forces;
//  - after_inversion(): left/right consistency on both wheels' per-sample results.
// Which wheel a finding blocks follows what the signal feeds: a tie-rod channel only its own
// wheel; an arm angle both (each wheel's lateral force is split by both loads); the common
// vehicle signals, the time base, the load plausibility, slip and left/right both.
// noexcept and allocation-free after construction.
#include <array>
#include <cstdint>

#include "tyrefric/estimator/monitors/amplifier_reset.hpp"
#include "tyrefric/estimator/monitors/input_health.hpp"
#include "tyrefric/estimator/monitors/kinematic_consistency.hpp"
#include "tyrefric/estimator/monitors/left_right_consistency.hpp"
#include "tyrefric/estimator/monitors/longitudinal_slip.hpp"
#include "tyrefric/estimator/monitors/monitors_config.hpp"
#include "tyrefric/estimator/monitors/tie_rod_clipping.hpp"
#include "tyrefric/estimator/monitors/tie_rod_offset.hpp"
#include "tyrefric/estimator/monitors/tie_rod_trend.hpp"
#include "tyrefric/estimator/monitors/wheel_load_plausibility.hpp"
#include "tyrefric/vehicle/bicycle_model.hpp"

namespace tyrefric::estimator::monitors {

// What the monitors need to know about the car and its sensors (from the estimator config).
struct SuiteParameters {
  vehicle::VehicleParameters vehicle;
  double tie_rod_newton_per_volt = 1000.0;  // [N/V]
  double tie_rod_output_range_v = 10.0;     // [V]
  int tie_rod_adc_bits = 16;                // signed
  double wheel_load_valid_min = 0.0;        // [N]
  double wheel_load_valid_max = 1e9;        // [N]
  double rolling_radius = 0.3;              // r_dyn [m]
  double adhesion_min = 0.05;               // lambda below: full sliding [-]
};

// One sample's raw signals (SI, docs/method.md 1) and the estimator's derived values.
struct SuiteInputs {
  double t = 0.0;                   // [s]
  double dt = 0.0;                  // the estimator's step, 0 when time did not advance [s]
  double steering_wheel_angle = 0.0, ay = 0.0, yaw_rate = 0.0, vx_sensor = 0.0, vy_sensor = 0.0;
  std::array<double, 2> tie_rod_force{};  // fl, fr [N]
  std::array<double, 2> arm_angle{};      // [rad]
  std::array<double, 2> wheel_load{};     // Fz from the table or the model [N]
  std::array<double, 2> wheel_speed{};    // front wheels [rad/s], NaN = absent
  double drive_torque = 0.0;              // front axle [N m], NaN = absent
  double vx = 0.0;                        // CG [m/s]
  double vy = 0.0;                        // CG [m/s]
};

struct SuiteResult {
  std::array<double, 2> tie_rod_force{};   // compensated where an offset is tracked [N]
  std::array<std::uint32_t, 2> wheel_flags{};
  std::uint32_t vehicle_flags = 0;
};

class MonitorSuite {
 public:
  // Input-health channel order (bit numbers of InputHealthStatus masks).
  enum Channel : unsigned {
    steering_wheel_angle, ay, yaw_rate, vx_sensor, vy_sensor, tie_rod_force_fl, tie_rod_force_fr,
    arm_angle_fl, arm_angle_fr, channel_count
  };

  MonitorSuite(const MonitorsConfig& config, const SuiteParameters& parameters) noexcept;

  SuiteResult before_inversion(const SuiteInputs& in) noexcept;
  // Flags for both wheels from the left/right monitor.
  std::uint32_t after_inversion(double dt, const WheelFrictionSample& left, const WheelFrictionSample& right,
                                double fy_front, double slip_angle_front) noexcept;
  void reset() noexcept;

  const MonitorsConfig& config() const noexcept { return config_; }
  const TieRodOffsetStatus& tie_rod_offset(int wheel) const noexcept { return offset_[wheel].status(); }
  const LeftRightStatus& left_right() const noexcept { return left_right_status_; }

 private:
  static std::array<double, channel_count> max_rates(const InputHealthConfig& c) noexcept;

  MonitorsConfig config_;
  SuiteParameters parameters_;
  InputHealthMonitor health_;
  std::array<TieRodOffsetMonitor, 2> offset_;
  std::array<TieRodTrendMonitor, 2> trend_;
  std::array<TieRodClippingMonitor, 2> clipping_;
  std::array<AmplifierResetMonitor, 2> reset_;
  WheelLoadPlausibilityMonitor load_;
  LongitudinalSlipMonitor slip_;
  KinematicConsistencyMonitor kinematics_;
  LeftRightConsistencyMonitor left_right_;
  LeftRightStatus left_right_status_;
  std::array<bool, 2> awaiting_zero_{{false, false}};  // reset seen, offset not re-learned yet
};

}  // namespace tyrefric::estimator::monitors
