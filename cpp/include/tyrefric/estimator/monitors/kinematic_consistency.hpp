#pragma once
// Kinematic consistency of the vehicle signals: the lateral acceleration at the CG is
// ay = dvy/dt + vx r (rigid body, docs/method.md 2), whatever the tyres do. ay and r come from the
// ESC, vx and vy from the optical sensor, so a bias or scale error of the yaw rate (or of ay, or
// of the optical sensor) breaks the identity. The monitor low-passes the residual
// ay - (dvy/dt + vx r) and flags `kinematics_inconsistent` when it exceeds
// abs_tolerance + rel_tolerance |ay| for `persistence_s`. It cannot say which signal is wrong,
// so both wheels are affected. Not an estimator of any of them.
#include "tyrefric/estimator/monitors/debounce.hpp"
#include "tyrefric/estimator/monitors/low_pass_gain.hpp"
#include "tyrefric/estimator/monitors/monitors_config.hpp"

namespace tyrefric::estimator::monitors {

class KinematicConsistencyMonitor {
 public:
  explicit KinematicConsistencyMonitor(const KinematicConsistencyConfig& config) noexcept;

  // dt [s]; ay [m/s^2]; yaw_rate [rad/s]; vx, vy at the CG [m/s].
  bool update(double dt, double ay, double yaw_rate, double vx, double vy) noexcept;
  double residual() const noexcept { return residual_; }  // filtered [m/s^2]
  void reset() noexcept;

 private:
  KinematicConsistencyConfig config_;
  LowPassGain gain_;
  double vy_ = 0.0, residual_ = 0.0, ay_ = 0.0;
  bool started_ = false;
  Debounce debounce_;
};

}  // namespace tyrefric::estimator::monitors
