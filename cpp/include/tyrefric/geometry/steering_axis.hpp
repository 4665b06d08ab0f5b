#pragma once
// The steering axis of a McPherson front corner (docs/method.md section 3): the line through the
// lower ball joint A2 (which moves with the control arm) and the upper strut mount B1 (fixed
// to the body). From the measured control-arm angle it gives the axis, caster and kingpin
// angles, and the position of any point of the upright (contact point, steering-arm ball
// joint) under bump and steer. It is rigid-body kinematics, not a compliance model: bushes,
// strut bending and tyre deflection are not represented.
//
// Frame: fixed to the body, origin on the ground under the centre of the front axle, ISO 8855
// axes (x forward, y left, z up). Right-side points are the mirror (y -> -y) of the left ones
// unless given separately.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace tyrefric::geometry {

enum class Side : std::uint8_t { left = 0, right = 1 };

const char* to_string(Side side) noexcept;

// Design positions (arm angle 0, zero steer) of one front corner [m].
struct SuspensionHardPoints {
  Eigen::Vector3d lower_ball_joint = Eigen::Vector3d::Zero();           // A2, moves with the control arm
  Eigen::Vector3d upper_strut_mount = Eigen::Vector3d::Zero();          // B1, fixed to the body
  Eigen::Vector3d control_arm_front_bush = Eigen::Vector3d::Zero();     // A1f, fixed to the body
  Eigen::Vector3d control_arm_rear_bush = Eigen::Vector3d::Zero();      // A1r, fixed to the body
  Eigen::Vector3d contact_patch_centre = Eigen::Vector3d::Zero();       // C, on the upright
  Eigen::Vector3d wheel_centre = Eigen::Vector3d::Zero();               // on the upright
  Eigen::Vector3d steering_arm_ball_joint = Eigen::Vector3d::Zero();    // S0, outer tie-rod joint
  Eigen::Vector3d rack_inner_joint = Eigen::Vector3d::Zero();           // R0, at zero rack travel
};

// The same corner seen in the mirror y -> -y (left <-> right).
SuspensionHardPoints mirrored(const SuspensionHardPoints& points);

// Where the upright is for one arm angle.
struct SteeringAxisPose {
  Eigen::Vector3d lower_ball_joint = Eigen::Vector3d::Zero();  // A2 at this arm angle [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();             // unit e = (B1 - A2)/|B1 - A2|, upwards
  Eigen::Quaterniond upright_rotation = Eigen::Quaterniond::Identity();  // design -> bumped upright
  double caster = 0.0;   // tau = atan2(-e_x, e_z) [rad], top leaning back > 0
  double kingpin = 0.0;  // sigma [rad], top leaning inboard > 0 on both sides
};

// The steered, jounced wheel on the ground (docs/method.md 3).
struct WheelPose {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();   // wheel centre [m]
  Eigen::Vector3d contact = Eigen::Vector3d::Zero();  // lowest point of the wheel's circle [m]
  Eigen::Vector3d heading = Eigen::Vector3d::UnitX(); // unit, the wheel's rolling direction in the ground plane
  Eigen::Vector3d lateral = Eigen::Vector3d::UnitY(); // unit, e_z x heading: the direction of the tyre's Fy
};

class SteeringAxisGeometry {
 public:
  // Validates the points (distinct pivots, B1 above A2, A2 off the arm's pivot axis);
  // throws std::invalid_argument naming the side and the problem.
  SteeringAxisGeometry(const SuspensionHardPoints& points, Side side);

  // Arm angle phi [rad]: > 0 is bump (A2 moves up) on both sides, 0 is the design position.
  // A2 is rotated about the pivot axis A1r -> A1f (Eigen::AngleAxis); the upright follows A2
  // and turns with the strut by the smallest rotation taking the design axis to the new one.
  SteeringAxisPose pose(double arm_angle) const noexcept;

  // A point fixed to the upright (design position `design_point`), after bump and after the
  // wheel is steered by `wheel_steer_angle` [rad, > 0 turns left] about the steering axis.
  Eigen::Vector3d upright_point(const SteeringAxisPose& pose, const Eigen::Vector3d& design_point,
                                double wheel_steer_angle) const noexcept;
  // The same with the steering rotation of steer_rotation(pose, angle), built once for several
  // points of one sample (the same numbers: Eigen applies an AngleAxis as this matrix).
  Eigen::Vector3d upright_point(const SteeringAxisPose& pose, const Eigen::Vector3d& design_point,
                                const Eigen::Matrix3d& steer_rotation) const noexcept;
  Eigen::Matrix3d steer_rotation(const SteeringAxisPose& pose, double wheel_steer_angle) const noexcept;

  // The wheel under bump and steer: its centre and spin axis turn with the upright; the ground
  // forces act at the lowest point of its circle, not at the design contact point carried
  // rigidly (which leaves the ground when the wheel turns about an inclined axis), and the
  // tyre's Fy acts along the wheel's lateral direction, not the body's y (docs/method.md 3).
  WheelPose wheel(const SteeringAxisPose& pose, double wheel_steer_angle) const noexcept;
  // The same with the steering rotation built once (steer_rotation).
  WheelPose wheel(const SteeringAxisPose& pose, const Eigen::Matrix3d& steer_rotation) const noexcept;

  // Contact point under bump and steer: wheel(pose, steer).contact (docs/method.md 3).
  Eigen::Vector3d contact_point(const SteeringAxisPose& pose, double wheel_steer_angle) const noexcept;

  const SuspensionHardPoints& hard_points() const noexcept { return points_; }
  Side side() const noexcept { return side_; }

 private:
  SuspensionHardPoints points_;
  Side side_;
  Eigen::Vector3d pivot_axis_;  // unit, A1r -> A1f
  double bump_sense_;           // +1 or -1: the rotation sense about pivot_axis_ that lifts A2
  Eigen::Vector3d design_axis_;
  Eigen::Vector3d design_spin_;  // unit spin axis at the design position, pointing outboard
  double wheel_radius_;          // |wheel centre - contact-patch centre| at the design position [m]
};

// Moment about the steering axis of a force F applied at P (docs/method.md 3):
// M_axis = e . ((P - A2) x F). Every torque of the thesis' sections 4.2-4.3 is this formula.
double moment_about_axis(const SteeringAxisPose& pose, const Eigen::Vector3d& point,
                         const Eigen::Vector3d& force) noexcept;

}  // namespace tyrefric::geometry
