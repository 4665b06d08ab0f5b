#pragma once
// Plausibility of the two front wheel loads from the arm-angle sensors (docs/method.md 2, 7.3):
//  - each load inside the calibrated range of the load table (the sensor saturates outside);
//  - the axle sum Fz_fl + Fz_fr near the static front-axle load m g l_R / L (lateral load
//    transfer moves load between the wheels but does not change the sum; ax is not an input,
//    so the tolerance has to cover longitudinal transfer and vertical dynamics);
//  - the left/right difference near the lateral transfer the measured ay implies,
//    Fz_fr - Fz_fl = 2 m ay h k_F / t_w (ay > 0 loads the right wheel).
// A saturated, frozen or drifting arm-angle sensor breaks the second or third test within
// `persistence_s`. Not an estimate of the wheel loads; the estimator still uses the table.
#include "tyrefric/estimator/monitors/debounce.hpp"
#include "tyrefric/estimator/monitors/monitors_config.hpp"
#include "tyrefric/vehicle/bicycle_model.hpp"

namespace tyrefric::estimator::monitors {

struct WheelLoadStatus {
  bool left_out_of_range = false;   // Fz_fl outside [valid_min, valid_max]
  bool right_out_of_range = false;  // Fz_fr outside
  double sum_error = 0.0;           // Fz_fl + Fz_fr - static axle load [N]
  double transfer_error = 0.0;      // (Fz_fr - Fz_fl) - 2 dFz(ay) [N]
  bool implausible = false;         // persistent sum or transfer error beyond tolerance
};

class WheelLoadPlausibilityMonitor {
 public:
  // valid_min, valid_max: calibrated load range per wheel [N].
  WheelLoadPlausibilityMonitor(const WheelLoadPlausibilityConfig& config, const vehicle::VehicleParameters& vehicle,
                               double valid_min, double valid_max) noexcept;

  WheelLoadStatus update(double dt, double fz_left, double fz_right, double ay) noexcept;
  double static_axle_load() const noexcept { return static_axle_load_; }  // [N]
  void reset() noexcept;

 private:
  WheelLoadPlausibilityConfig config_;
  double static_axle_load_, transfer_per_ay_;  // [N], [N/(m/s^2)] per wheel
  double valid_min_, valid_max_;
  Debounce debounce_;
};

}  // namespace tyrefric::estimator::monitors
