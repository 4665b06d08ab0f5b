#pragma once
// Longitudinal slip of the front wheels. The estimator inverts a pure-lateral-slip brush model
// (docs/method.md 5, 8); drive or brake torque makes the slip combined and the inversion wrong (a
// front-wheel-drive car under traction is the thesis' own first caveat). So the monitor flags,
// it does not estimate: a front wheel's slip ratio kappa = (omega r_dyn - v_w) / v_w beyond a
// threshold, where v_w = vx -/+ r t_w / 2 is the wheel centre's longitudinal speed (left wheel at
// +t_w/2), or an optional drive/brake torque signal beyond a threshold. The flag is held
// `hold_s` after the last slipping sample. Missing signals (NaN) are simply not used.
#include "tyrefric/estimator/monitors/monitors_config.hpp"

namespace tyrefric::estimator::monitors {

struct LongitudinalSlipStatus {
  double slip_ratio_left = 0.0, slip_ratio_right = 0.0;  // kappa, 0 where not available [-]
  bool slipping = false;                                 // flag (held)
};

class LongitudinalSlipMonitor {
 public:
  // rolling_radius: dynamic rolling radius r_dyn [m]; track_width: front track t_w [m].
  LongitudinalSlipMonitor(const LongitudinalSlipConfig& config, double rolling_radius, double track_width) noexcept;

  // vx [m/s] and yaw_rate [rad/s] at the CG; wheel speeds [rad/s] (NaN = absent);
  // drive_torque at the front axle [N m] (NaN = absent).
  LongitudinalSlipStatus update(double dt, double vx, double yaw_rate, double wheel_speed_left,
                                double wheel_speed_right, double drive_torque) noexcept;
  void reset() noexcept;

 private:
  LongitudinalSlipConfig config_;
  double rolling_radius_, track_width_;
  double since_slip_ = 1e300;
};

}  // namespace tyrefric::estimator::monitors
