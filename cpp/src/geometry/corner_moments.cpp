#include "tyrefric/geometry/corner_moments.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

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
    const WheelPose wheel = axis().wheel(pose, 0.0);
    const double mirror = side == Side::left ? 1.0 : -1.0;  // the right tyre is the left one's mirror image
    const double moment =
        moment_about_axis(pose, wheel.contact, Eigen::Vector3d(0.0, 0.0, vertical_.reset_load)) +
        moment_about_axis(pose, wheel.contact, mirror * vertical_.reset_lateral_force * wheel.lateral) +
        mirror * vertical_.reset_aligning_moment * pose.axis.z();
    bool valid = false;
    bool extrapolated = false;
    const double lever = lever_arm(pose, axis().steer_rotation(pose, 0.0), 0.0, vertical_.reset_arm_angle, &valid,
                                   &extrapolated);
    if (!valid || std::fabs(lever) < kMinLeverArm) {
      throw std::invalid_argument(std::string("suspension.") + to_string(side) +
                                  ": the tie-rod lever straight ahead at the reset arm angle " +
                                  std::to_string(vertical_.reset_arm_angle) + " rad is " + std::to_string(lever) +
                                  " m; vertical_load_moment = \"relative_to_reset\" needs |lever| >= 1 mm");
    }
    reset_tie_rod_force_ = moment / lever;
  }
}

double CornerKinematics::lever_arm(const SteeringAxisPose& pose, const Eigen::Matrix3d& steer_rotation, double steer,
                                   double arm_angle, bool* valid, bool* extrapolated) const noexcept {
  if (lever_table_) {
    const auto l = lever_table_->lookup(steer, arm_angle, axis().side());
    *extrapolated = l.extrapolated;
    *valid = true;
    return l.lever_arm;
  }
  const TieRodPose rod = rod_.pose(pose, steer_rotation);
  *extrapolated = false;
  *valid = rod.valid;
  return rod.lever_arm;
}

void CornerKinematics::add_steer(AngleGeometry& g, double steer, double arm_angle) const noexcept {
  const Eigen::Matrix3d steer_rotation = axis().steer_rotation(g.pose, steer);  // one sincos for both points
  g.lever_arm = lever_arm(g.pose, steer_rotation, steer, arm_angle, &g.lever_valid, &g.lever_extrapolated);
  g.wheel = axis().wheel(g.pose, steer_rotation);
}

namespace {
std::uint64_t bits_of(double v) noexcept {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
}  // namespace

const CornerKinematics::AngleGeometry& CornerKinematics::remembered(double steer, double arm_angle) noexcept {
  const std::uint64_t arm_bits = bits_of(arm_angle), steer_bits = bits_of(steer);
  for (const RememberedGeometry& r : geometries_) {
    if (r.known && r.arm_bits == arm_bits && r.steer_bits == steer_bits) return r.geometry;
  }
  RememberedGeometry& g = geometries_[next_geometry_];
  next_geometry_ = (next_geometry_ + 1) % kRemembered;
  g.known = false;
  const SteeringAxisPose* pose = nullptr;
  for (const RememberedPose& r : poses_) {
    if (r.known && r.arm_bits == arm_bits) pose = &r.pose;
  }
  if (!pose) {
    RememberedPose& p = poses_[next_pose_];
    next_pose_ = (next_pose_ + 1) % kRemembered;
    p.pose = axis().pose(arm_angle);
    p.arm_bits = arm_bits;
    p.known = true;
    pose = &p.pose;
  }
  g.geometry.pose = *pose;
  add_steer(g.geometry, steer, arm_angle);
  g.arm_bits = arm_bits;
  g.steer_bits = steer_bits;
  g.known = true;
  return g.geometry;
}

CornerMoments CornerKinematics::external_moments(const AngleGeometry& g, double fy, double fz) const noexcept {
  CornerMoments m;
  const SteeringAxisPose& pose = g.pose;
  m.caster_angle = pose.caster;
  m.kingpin_angle = pose.kingpin;
  m.axis_vertical = pose.axis.z();
  m.lever_arm = g.lever_arm;
  m.lever_extrapolated = g.lever_extrapolated;
  m.valid = g.lever_valid && std::fabs(m.lever_arm) >= kMinLeverArm && pose.axis.z() >= kMinAxisVertical;
  m.caster = moment_about_axis(pose, g.wheel.contact, fy * g.wheel.lateral);  // docs/method.md 3, caster part
  if (vertical_.mode != VerticalLoadMoment::none) {
    m.vertical = moment_about_axis(pose, g.wheel.contact, Eigen::Vector3d(0.0, 0.0, fz));
  }
  return m;
}

CornerMoments CornerKinematics::with_tie_rod_force(CornerMoments m, double tie_rod_force) const noexcept {
  if (!m.valid) return m;
  m.total = (tie_rod_force + reset_tie_rod_force_) * m.lever_arm;  // docs/method.md 3, the chain's zero
  m.pneumatic = m.total - m.caster - m.vertical;  // docs/method.md 3
  m.tyre = m.pneumatic / m.axis_vertical;                      // M_pneu = Mz e_z
  return m;
}

double CornerKinematics::balancing_force(const CornerMoments& m, double mz) const noexcept {
  if (!m.valid) return 0.0;
  const double total = m.caster + m.vertical + mz * m.axis_vertical;
  return total / m.lever_arm - reset_tie_rod_force_;
}

CornerMoments CornerKinematics::from_tie_rod_force(double tie_rod_force, double fy, double fz, double steer,
                                                   double arm_angle) const noexcept {
  AngleGeometry g;
  g.pose = axis().pose(arm_angle);
  add_steer(g, steer, arm_angle);
  return with_tie_rod_force(external_moments(g, fy, fz), tie_rod_force);
}

CornerMoments CornerKinematics::from_tie_rod_force(double tie_rod_force, double fy, double fz, double steer,
                                                   double arm_angle) noexcept {
  return with_tie_rod_force(external_moments(remembered(steer, arm_angle), fy, fz), tie_rod_force);
}

double CornerKinematics::tie_rod_force(double fy, double mz, double fz, double steer, double arm_angle) const noexcept {
  AngleGeometry g;
  g.pose = axis().pose(arm_angle);
  add_steer(g, steer, arm_angle);
  return balancing_force(external_moments(g, fy, fz), mz);
}

double CornerKinematics::tie_rod_force(double fy, double mz, double fz, double steer, double arm_angle) noexcept {
  return balancing_force(external_moments(remembered(steer, arm_angle), fy, fz), mz);
}

}  // namespace tyrefric::geometry
