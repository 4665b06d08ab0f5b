#include "tyrefric/geometry/steering_axis.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tyrefric::geometry {

const char* to_string(Side side) noexcept { return side == Side::left ? "left" : "right"; }

SuspensionHardPoints mirrored(const SuspensionHardPoints& p) {
  const auto m = [](const Eigen::Vector3d& v) { return Eigen::Vector3d(v.x(), -v.y(), v.z()); };
  SuspensionHardPoints out;
  out.lower_ball_joint = m(p.lower_ball_joint);
  out.upper_strut_mount = m(p.upper_strut_mount);
  out.control_arm_front_bush = m(p.control_arm_front_bush);
  out.control_arm_rear_bush = m(p.control_arm_rear_bush);
  out.contact_patch_centre = m(p.contact_patch_centre);
  out.wheel_centre = m(p.wheel_centre);
  out.steering_arm_ball_joint = m(p.steering_arm_ball_joint);
  out.rack_inner_joint = m(p.rack_inner_joint);
  return out;
}

namespace {
void require(bool ok, Side side, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("suspension.") + to_string(side) + ": " + what);
}
}  // namespace

SteeringAxisGeometry::SteeringAxisGeometry(const SuspensionHardPoints& points, Side side)
    : points_(points), side_(side) {
  const Eigen::Vector3d pivot = points.control_arm_front_bush - points.control_arm_rear_bush;
  require(pivot.norm() > 1e-3, side,
          "control_arm_front_bush_m and control_arm_rear_bush_m must be at least 1 mm apart, got " +
              std::to_string(pivot.norm() * 1e3) + " mm");
  pivot_axis_ = pivot.normalized();
  const Eigen::Vector3d strut = points.upper_strut_mount - points.lower_ball_joint;
  require(strut.z() > 0.0, side,
          "upper_strut_mount_m must lie above lower_ball_joint_m (steering axis pointing up), got dz = " +
              std::to_string(strut.z()) + " m");
  design_axis_ = strut.normalized();
  const Eigen::Vector3d lever = points.lower_ball_joint - points.control_arm_rear_bush;
  // Vertical velocity of A2 for a positive rotation about the pivot axis decides the bump sense.
  const double lift = pivot_axis_.cross(lever).z();
  require(std::fabs(lift) > 1e-6, side,
          "lower_ball_joint_m must not lie on the control-arm pivot axis (arm angle would not move it)");
  bump_sense_ = lift > 0.0 ? 1.0 : -1.0;
  const Eigen::Vector3d radial = points.wheel_centre - points.contact_patch_centre;
  wheel_radius_ = radial.norm();
  require(wheel_radius_ > 0.05, side,
          "wheel_centre_m must lie at least 50 mm above contact_patch_centre_m (the loaded radius), got " +
              std::to_string(wheel_radius_ * 1e3) + " mm");
  const Eigen::Vector3d spin = radial.cross(Eigen::Vector3d::UnitX());
  require(spin.norm() > 0.5 * wheel_radius_, side,
          "wheel_centre_m - contact_patch_centre_m must be closer to vertical than 60 deg from it");
  // The design wheel plane contains x; its spin axis points outboard on either side.
  design_spin_ = spin.normalized() * (side == Side::left ? 1.0 : -1.0);
}

SteeringAxisPose SteeringAxisGeometry::pose(double arm_angle) const noexcept {
  SteeringAxisPose out;
  const double phi = std::isfinite(arm_angle) ? arm_angle : 0.0;
  const Eigen::AngleAxisd arm_rotation(bump_sense_ * phi, pivot_axis_);
  out.lower_ball_joint = points_.control_arm_rear_bush +
                         arm_rotation * (points_.lower_ball_joint - points_.control_arm_rear_bush);
  out.axis = (points_.upper_strut_mount - out.lower_ball_joint).normalized();
  out.upright_rotation = Eigen::Quaterniond::FromTwoVectors(design_axis_, out.axis);
  const Eigen::Vector3d& e = out.axis;
  out.caster = std::atan2(-e.x(), e.z());  // docs/method.md 3
  out.kingpin = side_ == Side::left ? std::atan2(-e.y(), e.z()) : std::atan2(e.y(), e.z());
  return out;
}

Eigen::Matrix3d SteeringAxisGeometry::steer_rotation(const SteeringAxisPose& pose,
                                                     double wheel_steer_angle) const noexcept {
  const double steer = std::isfinite(wheel_steer_angle) ? wheel_steer_angle : 0.0;
  return Eigen::AngleAxisd(steer, pose.axis).toRotationMatrix();
}

Eigen::Vector3d SteeringAxisGeometry::upright_point(const SteeringAxisPose& pose,
                                                    const Eigen::Vector3d& design_point,
                                                    const Eigen::Matrix3d& steer_rotation) const noexcept {
  const Eigen::Vector3d bumped_offset = pose.upright_rotation * (design_point - points_.lower_ball_joint);
  return pose.lower_ball_joint + steer_rotation * bumped_offset;
}

Eigen::Vector3d SteeringAxisGeometry::upright_point(const SteeringAxisPose& pose,
                                                    const Eigen::Vector3d& design_point,
                                                    double wheel_steer_angle) const noexcept {
  return upright_point(pose, design_point, steer_rotation(pose, wheel_steer_angle));
}

WheelPose SteeringAxisGeometry::wheel(const SteeringAxisPose& pose, double wheel_steer_angle) const noexcept {
  return wheel(pose, steer_rotation(pose, wheel_steer_angle));
}

WheelPose SteeringAxisGeometry::wheel(const SteeringAxisPose& pose, const Eigen::Matrix3d& steer_rotation) const noexcept {
  WheelPose w;
  w.centre = upright_point(pose, points_.wheel_centre, steer_rotation);
  const Eigen::Vector3d spin = steer_rotation * (pose.upright_rotation * design_spin_);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Lowest point of the circle (centre, radius, plane normal `spin`): down along the plane's
  // steepest direction. The spin axis of a road wheel is never vertical, so the norm is > 0.
  w.contact = w.centre - wheel_radius_ * (up - up.dot(spin) * spin).normalized();
  Eigen::Vector3d heading = spin.cross(up) * (side_ == Side::left ? 1.0 : -1.0);
  heading.z() = 0.0;
  w.heading = heading.normalized();
  w.lateral = up.cross(w.heading);
  return w;
}

Eigen::Vector3d SteeringAxisGeometry::contact_point(const SteeringAxisPose& pose,
                                                    double wheel_steer_angle) const noexcept {
  return wheel(pose, wheel_steer_angle).contact;
}

double moment_about_axis(const SteeringAxisPose& pose, const Eigen::Vector3d& point,
                         const Eigen::Vector3d& force) noexcept {
  return pose.axis.dot((point - pose.lower_ball_joint).cross(force));
}

}  // namespace tyrefric::geometry
