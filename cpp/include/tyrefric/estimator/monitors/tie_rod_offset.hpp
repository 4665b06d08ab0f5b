#pragma once
// Tie-rod chain offset monitor. A piezo chain (load washer + charge amplifier) drifts: its zero
// moves slowly (leakage) or steps (a disturbed reset, a cable). While the car drives straight at
// low lateral acceleration and yaw rate the tyre's lateral force and aligning moment are near zero
// (docs/method.md 5: Mz = -t Fy), so the measured tie-rod force there is the chain's offset. The monitor
// tracks it with a low-pass over straight samples only, subtracts it while it is within the
// compensation limit ("compensated", informational), and raises "drift" (blocking) when the
// offset is beyond that limit or the straight-line residual stays large (the offset is moving
// faster than the tracker). It cannot see an offset change during a long corner: that is what the
// left/right consistency monitor is for. Not a tyre model, not a calibration of the sensitivity.
#include "tyrefric/estimator/monitors/debounce.hpp"
#include "tyrefric/estimator/monitors/low_pass_gain.hpp"
#include "tyrefric/estimator/monitors/monitors_config.hpp"

namespace tyrefric::estimator::monitors {

struct TieRodOffsetStatus {
  double offset = 0.0;             // tracked offset of the measured force [N]
  double compensated_force = 0.0;  // measured force minus the offset where compensated [N]
  bool straight = false;           // this sample counts as straight driving
  bool offset_known = false;       // enough straight driving since start (or since invalidate())
  bool compensated = false;        // |offset| above the flag threshold and within the limit
  bool drift = false;              // fault: offset beyond the limit, or a persistent residual
};

class TieRodOffsetMonitor {
 public:
  explicit TieRodOffsetMonitor(const TieRodOffsetConfig& config) noexcept;

  // dt [s] since the previous sample; force [N]; vx [m/s]; ay [m/s^2]; yaw_rate [rad/s];
  // steering_wheel_angle [rad]. Non-finite inputs count as "not straight" and pass the force on.
  TieRodOffsetStatus update(double dt, double force, double vx, double ay, double yaw_rate,
                            double steering_wheel_angle) noexcept;
  // The chain's zero is unknown again (after an amplifier reset under load): forget the offset.
  void invalidate() noexcept;
  void reset() noexcept;
  const TieRodOffsetStatus& status() const noexcept { return status_; }

 private:
  TieRodOffsetConfig config_;
  LowPassGain residual_gain_, tracking_gain_;
  double offset_ = 0.0, residual_ = 0.0, straight_time_ = 0.0;
  Debounce residual_debounce_;
  TieRodOffsetStatus status_;
};

}  // namespace tyrefric::estimator::monitors
