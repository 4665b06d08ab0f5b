#pragma once
// Front wheel loads (docs/method.md 2, 7.3): from the control-arm angle through a calibrated table
// (reference car), valid only inside the calibrated load range; or, for cars without arm
// sensors, a load-transfer model: static front-axle load split evenly plus lateral transfer
// dFz = m ay h / t_w * k_F per wheel (longitudinal transfer needs ax, which is not an input).
#include <vector>

#include "tyrefric/vehicle/bicycle_model.hpp"

namespace tyrefric::vehicle {

inline constexpr double kStandardGravity = 9.80665;  // [m/s^2]

struct WheelLoad {
  double fz = 0.0;            // [N]
  bool out_of_range = false;  // outside the table or the calibrated valid range, or non-finite input
};

class WheelLoadTable {
 public:
  // arm_angles [rad] strictly increasing, loads [N] strictly increasing (so the table can be
  // inverted), valid range [N] with 0 <= min < max. Throws std::invalid_argument.
  WheelLoadTable(std::vector<double> arm_angles, std::vector<double> loads, double valid_min, double valid_max);

  WheelLoad load(double arm_angle) const noexcept;
  // Inverse (for simulation): the arm angle [rad] at which the table gives `fz` [N]; beyond
  // the table, the edge segments extended (the simulator's sensors keep turning).
  double arm_angle(double fz) const noexcept;

  double valid_min() const noexcept { return valid_min_; }
  double valid_max() const noexcept { return valid_max_; }
  const std::vector<double>& arm_angles() const noexcept { return arm_angles_; }
  const std::vector<double>& loads() const noexcept { return loads_; }

 private:
  std::vector<double> arm_angles_, loads_;
  double valid_min_, valid_max_;
};

struct FrontWheelLoads {
  double left = 0.0;   // [N]
  double right = 0.0;  // [N]
};

// Model-based fallback: m g l_R / L / 2 -/+ m ay h k_F / t_w (ay > 0 loads the right wheel).
FrontWheelLoads load_transfer_wheel_loads(const VehicleParameters& p, double ay) noexcept;

}  // namespace tyrefric::vehicle
