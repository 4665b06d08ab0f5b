#pragma once
// Tie-rod drift in a corner. The straight-line offset monitor cannot see a chain that drifts while
// the car is cornering; but in a steady corner the tie-rod force is steady too, apart from the part
// that follows the lateral acceleration (a coasting car's ay falls with its speed, and the force
// with it, roughly in proportion: docs/method.md 2-3, Fy and so M_tot scale with ay). So the monitor
// low-passes the force's rate of change and removes the part explained by ay,
//     residual rate = dF/dt - (F/ay) * d(ay)/dt,
// while the steering-wheel angle is steady and |ay| is large enough; a residual rate beyond
// `max_drift_rate` for `persistence_s` is a drift (flag tie_rod_offset_drift). Not a model of the
// tyre: a genuinely changing surface changes F at constant ay too, but a step (over in one
// filter time), not a sustained trend.
#include "tyrefric/estimator/monitors/debounce.hpp"
#include "tyrefric/estimator/monitors/low_pass_gain.hpp"
#include "tyrefric/estimator/monitors/monitors_config.hpp"

namespace tyrefric::estimator::monitors {

class TieRodTrendMonitor {
 public:
  explicit TieRodTrendMonitor(const TieRodTrendConfig& config) noexcept;

  // dt [s]; force [N]; ay [m/s^2]; steering_wheel_angle [rad]. Returns the drift flag.
  bool update(double dt, double force, double ay, double steering_wheel_angle) noexcept;
  double residual_rate() const noexcept { return residual_rate_; }  // [N/s]
  void reset() noexcept;

 private:
  TieRodTrendConfig config_;
  LowPassGain gain_;
  double force_ = 0.0, ay_ = 0.0, swa_ = 0.0;           // low-passed values
  double force_rate_ = 0.0, ay_rate_ = 0.0, swa_rate_ = 0.0;
  double residual_rate_ = 0.0;
  bool started_ = false;
  Debounce debounce_;
};

}  // namespace tyrefric::estimator::monitors
