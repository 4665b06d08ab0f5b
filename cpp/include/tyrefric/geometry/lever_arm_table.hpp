#pragma once
// Optional calibrated tie-rod lever arm lever(delta_w, phi) exported from a kinematics tool
// (docs/method.md 3, "beyond the thesis"; the thesis recommends it). It replaces the computed
// lever arm of geometry/tie_rod: M_tot = F_TR * lever. The table is given for the LEFT wheel;
// the right wheel is its mirror image: lever_right(delta, phi) = -lever_left(-delta, phi).
#include <vector>

#include "tyrefric/geometry/steering_axis.hpp"

namespace tyrefric::geometry {

struct LeverArmLookup {
  double lever_arm = 0.0;     // M_tot per unit tie-rod tension [m]
  bool extrapolated = false;  // outside the table: value at the nearest edge
};

class LeverArmTable {
 public:
  // steering_angles [rad] and arm_angles [rad] strictly increasing (>= 2 each);
  // lever_arms[i][j] at steering_angles[i], arm_angles[j] [m]. Throws std::invalid_argument.
  LeverArmTable(std::vector<double> steering_angles, std::vector<double> arm_angles,
                std::vector<std::vector<double>> lever_arms);

  // Bilinear interpolation, clamped at the edges.
  LeverArmLookup lookup(double wheel_steer_angle, double arm_angle, Side side) const noexcept;

  const std::vector<double>& steering_angles() const noexcept { return steering_angles_; }
  const std::vector<double>& arm_angles() const noexcept { return arm_angles_; }
  const std::vector<std::vector<double>>& lever_arms() const noexcept { return lever_arms_; }

 private:
  std::vector<double> steering_angles_;
  std::vector<double> arm_angles_;
  std::vector<std::vector<double>> lever_arms_;
};

}  // namespace tyrefric::geometry
