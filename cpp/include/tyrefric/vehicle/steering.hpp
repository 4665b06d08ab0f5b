#pragma once
// Front-wheel steering angle from the steering-wheel angle (docs/method.md 2): delta = SWA / i_s,
// or a calibrated table delta(SWA) that replaces the constant ratio. Both wheels get the same
// delta (no Ackermann table yet).
#include <vector>

namespace tyrefric::vehicle {

struct SteeringAngle {
  double wheel_angle = 0.0;  // delta [rad], > 0 turns left
  bool out_of_range = false; // steering-wheel angle outside the table (clamped) or non-finite
};

class SteeringModel {
 public:
  // Constant ratio i_s > 0 (steering-wheel angle / road-wheel angle).
  explicit SteeringModel(double ratio);
  // Table: steering-wheel angles [rad] and road-wheel angles [rad], both strictly increasing.
  SteeringModel(std::vector<double> steering_wheel_angles, std::vector<double> wheel_angles);

  SteeringAngle wheel_angle(double steering_wheel_angle) const noexcept;
  // The inverse (for simulation): steering-wheel angle [rad] giving road-wheel angle delta.
  SteeringAngle steering_wheel_angle(double wheel_angle) const noexcept;

  bool uses_table() const noexcept { return !swa_.empty(); }
  double ratio() const noexcept { return ratio_; }

 private:
  double ratio_ = 1.0;
  std::vector<double> swa_, delta_;
};

}  // namespace tyrefric::vehicle
