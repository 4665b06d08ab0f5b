#include "tyrefric/geometry/tie_rod.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tyrefric::geometry {
namespace {
constexpr double kMinLeverArm = 1e-3;  // [m]: below this the force is not determined by the moment
}

TieRodGeometry::TieRodGeometry(const SteeringAxisGeometry& axis)
    : axis_(axis),
      length_((axis.hard_points().steering_arm_ball_joint - axis.hard_points().rack_inner_joint).norm()) {
  const std::string where = std::string("suspension.") + to_string(axis.side());
  if (!(length_ > 0.01)) {
    throw std::invalid_argument(where + ": steering_arm_ball_joint_m and rack_inner_joint_m must be at least "
                                "1 cm apart (tie-rod length), got " + std::to_string(length_) + " m");
  }
  const TieRodPose design = pose(axis_.pose(0.0), 0.0);
  if (!design.valid || std::fabs(design.lever_arm) < kMinLeverArm) {
    throw std::invalid_argument(where + ": the tie rod has no lever arm about the steering axis at the design "
                                "position (expected |lever| >= 1 mm, got " +
                                std::to_string(design.lever_arm) + " m)");
  }
}

TieRodPose TieRodGeometry::pose(const SteeringAxisPose& axis_pose, double wheel_steer_angle) const noexcept {
  return pose(axis_pose, axis_.steer_rotation(axis_pose, wheel_steer_angle));
}

TieRodPose TieRodGeometry::pose(const SteeringAxisPose& axis_pose, const Eigen::Matrix3d& steer_rotation) const noexcept {
  TieRodPose out;
  const SuspensionHardPoints& p = axis_.hard_points();
  out.outer_joint = axis_.upright_point(axis_pose, p.steering_arm_ball_joint, steer_rotation);
  const Eigen::Vector3d& s = out.outer_joint;
  const Eigen::Vector3d& r0 = p.rack_inner_joint;
  // |S - R| = l with R = (R0x, Ry, R0z): a circle/line intersection with two roots; the rack
  // stays on the side of its design position, so take the root nearest to R0y.
  const double dx = s.x() - r0.x(), dz = s.z() - r0.z();
  const double reach_sq = length_ * length_ - dx * dx - dz * dz;
  if (!(reach_sq >= 0.0)) {
    out.inner_joint = r0;
    return out;  // invalid
  }
  const double reach = std::sqrt(reach_sq);
  const double y_a = s.y() - reach, y_b = s.y() + reach;
  const double ry = std::fabs(y_a - r0.y()) <= std::fabs(y_b - r0.y()) ? y_a : y_b;
  out.inner_joint = Eigen::Vector3d(r0.x(), ry, r0.z());
  out.rack_position = ry - r0.y();
  out.direction = (s - out.inner_joint) / length_;
  // M_tot per unit tension: the aligning moment the tie rod supports, i.e. the negative of the
  // tie-rod force's own moment e.((S - A2) x (-F u)) on the upright (equilibrium about the axis).
  out.lever_arm = moment_about_axis(axis_pose, s, out.direction);
  out.valid = std::isfinite(out.lever_arm);
  if (!out.valid) out.lever_arm = 0.0;
  return out;
}

double total_moment_from_tie_rod_force(const TieRodPose& pose, double tie_rod_force) noexcept {
  return pose.valid ? tie_rod_force * pose.lever_arm : 0.0;
}

double tie_rod_force_from_total_moment(const TieRodPose& pose, double total_moment) noexcept {
  if (!pose.valid || std::fabs(pose.lever_arm) < kMinLeverArm) return 0.0;
  return total_moment / pose.lever_arm;
}

}  // namespace tyrefric::geometry
