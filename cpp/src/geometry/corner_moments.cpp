#include "tyrefric/geometry/corner_moments.hpp"

#include <cmath>

namespace tyrefric::geometry {
namespace {
constexpr double kMinAxisVertical = 0.1;  // e_z below this: axis too flat to project Mz (never on a car)
constexpr double kMinLeverArm = 1e-3;     // [m]
}  // namespace

CornerKinematics::CornerKinematics(const SuspensionHardPoints& points, Side side,
                                   std::optional<LeverArmTable> lever_arm_table,
                                   VerticalLoadMomentModel vertical_load_moment)
    : rod_(SteeringAxisGeometry(points, side)), lever_table_(std::move(lever_arm_table)),
      vertical_(vertical_load_moment) {
  if (vertical_.mode == VerticalLoadMoment::relative_to_reset) {
    const SteeringAxisPose pose = axis().pose(vertical_.reset_arm_angle);
    reset_vertical_moment_ = moment_about_axis(pose, axis().contact_point(pose, 0.0),
                                               Eigen::Vector3d(0.0, 0.0, vertical_.reset_load));
  }
}

CornerMoments CornerKinematics::external_moments(double fy, double fz, double steer, double arm_angle) const noexcept {
  CornerMoments m;
  const SteeringAxisPose pose = axis().pose(arm_angle);
  const Eigen::Matrix3d steer_rotation = axis().steer_rotation(pose, steer);  // one sincos for both points
  m.caster_angle = pose.caster;
  m.kingpin_angle = pose.kingpin;
  m.axis_vertical = pose.axis.z();
  if (lever_table_) {
    const auto l = lever_table_->lookup(steer, arm_angle, axis().side());
    m.lever_arm = l.lever_arm;
    m.lever_extrapolated = l.extrapolated;
    m.valid = true;
  } else {
    const TieRodPose rod = rod_.pose(pose, steer_rotation);
    m.lever_arm = rod.lever_arm;
    m.valid = rod.valid;
  }
  m.valid = m.valid && std::fabs(m.lever_arm) >= kMinLeverArm && pose.axis.z() >= kMinAxisVertical;
  const Eigen::Vector3d c = axis().upright_point(pose, axis().hard_points().contact_patch_centre, steer_rotation);
  m.caster = moment_about_axis(pose, c, Eigen::Vector3d(0.0, fy, 0.0));  // docs/method.md 3, caster part
  if (vertical_.mode != VerticalLoadMoment::none) {
    m.vertical = moment_about_axis(pose, c, Eigen::Vector3d(0.0, 0.0, fz)) - reset_vertical_moment_;
  }
  return m;
}

CornerMoments CornerKinematics::from_tie_rod_force(double tie_rod_force, double fy, double fz, double steer,
                                                   double arm_angle) const noexcept {
  CornerMoments m = external_moments(fy, fz, steer, arm_angle);
  if (!m.valid) return m;
  m.total = tie_rod_force * m.lever_arm;
  m.pneumatic = m.total - m.caster - m.vertical;  // docs/method.md 3
  m.tyre = m.pneumatic / m.axis_vertical;                      // M_pneu = Mz e_z
  return m;
}

double CornerKinematics::tie_rod_force(double fy, double mz, double fz, double steer, double arm_angle) const noexcept {
  const CornerMoments m = external_moments(fy, fz, steer, arm_angle);
  if (!m.valid) return 0.0;
  const double total = m.caster + m.vertical + mz * m.axis_vertical;
  return total / m.lever_arm;
}

}  // namespace tyrefric::geometry
