#pragma once
// Front-wheel steering angle from the steering-wheel angle (docs/method.md 2): delta = SWA / i_s,
// or a calibrated table delta(SWA) that replaces the constant ratio. Both wheels get the same
// delta (no Ackermann table yet); each wheel then turns by its static toe and its compliance steer
// (WheelAlignment, docs/method.md 2, "Split by slip angle").
#include <vector>

namespace tyrefric::vehicle {

struct SteeringAngle {
  double wheel_angle = 0.0;  // delta [rad], > 0 turns left
  bool out_of_range = false; // steering-wheel angle outside the table (clamped) or non-finite
};

// A front wheel's steer angle is not the rack's delta: a static toe-in turns each wheel's front
// inboard (alignment spec), and a lateral force steers it out of the turn through the bushings
// (compliance steer): delta_l = delta - toe_in - c Fy_l, delta_r = delta + toe_in - c Fy_r (ISO 8855:
// Fy > 0 to the left). The two differ by 2 toe_in + c (Fy_r - Fy_l), which is what the slip-angle
// split reads; a common error (the steering ratio) largely cancels in its ratio. Zero: delta for both.
struct WheelAlignment {
  double toe_in = 0.0;            // per front wheel [rad], > 0 points the wheel's front inboard
  double compliance_steer = 0.0;  // [rad/N], > 0 steers out of the turn
};

struct WheelSteerAngles {
  double left = 0.0, right = 0.0;  // [rad], > 0 turns left
};

// noexcept and allocation-free: the lateral forces are the wheels' latest known ones.
WheelSteerAngles wheel_steer_angles(double delta, const WheelAlignment& alignment, double fy_left,
                                    double fy_right) noexcept;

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
