// Steering axis, moment about the axis, tie rod and lever-arm table against hand calculations
// on the bundled (representative) hard points of docs/method.md 3.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "eigen_near.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/geometry/corner_moments.hpp"
#include "tyrefric/geometry/lever_arm_table.hpp"
#include "tyrefric/geometry/steering_axis.hpp"
#include "tyrefric/geometry/tie_rod.hpp"

using namespace tyrefric::geometry;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

SuspensionHardPoints default_left() {
  return tyrefric::estimator::load_config(std::string(TYREFRIC_SOURCE_DIR) +
                                          "/python/tyrefric/data/golf_mk5_variant.toml")
      .suspension_left;
}
}  // namespace

TEST(SteeringAxis, CasterAndKingpinOfTheDefaultHardPoints) {
  // B1 - A2 = (-0.075 - 0.010, 0.600 - 0.745, 0.780 - 0.150) = (-0.085, -0.145, 0.630):
  // caster = atan(0.085/0.630) = 7.684 deg, kingpin = atan(0.145/0.630) = 12.961 deg.
  const SteeringAxisGeometry left(default_left(), Side::left);
  const SteeringAxisPose pose = left.pose(0.0);
  EXPECT_NEAR(pose.caster / kDeg, 7.684, 1e-3);
  EXPECT_NEAR(pose.kingpin / kDeg, 12.961, 1e-3);
  EXPECT_NEAR(std::round(pose.caster / kDeg * 10) / 10, 7.7, 1e-12);
  EXPECT_NEAR(std::round(pose.kingpin / kDeg * 10) / 10, 13.0, 1e-12);
  EXPECT_EIGEN_NEAR(pose.axis, Vector3d(-0.085, -0.145, 0.630) / std::sqrt(0.42515), 1e-12, 0);
}

TEST(SteeringAxis, RightSideIsTheMirrorImage) {
  const SteeringAxisGeometry left(default_left(), Side::left);
  const SteeringAxisGeometry right(mirrored(default_left()), Side::right);
  for (double phi : {-0.1, 0.0, 0.05, 0.12}) {
    const auto l = left.pose(phi), r = right.pose(phi);
    EXPECT_NEAR(l.caster, r.caster, 1e-12);
    EXPECT_NEAR(l.kingpin, r.kingpin, 1e-12);
    EXPECT_EIGEN_NEAR(r.lower_ball_joint, Vector3d(l.lower_ball_joint.x(), -l.lower_ball_joint.y(),
                                                   l.lower_ball_joint.z()), 1e-12, 0);
  }
}

TEST(SteeringAxis, BumpRaisesTheBallJointOnBothSidesAndKeepsItsRadius) {
  const auto pts = default_left();
  for (Side side : {Side::left, Side::right}) {
    const auto p = side == Side::left ? pts : mirrored(pts);
    const SteeringAxisGeometry g(p, side);
    const Vector3d a2 = g.pose(5 * kDeg).lower_ball_joint;
    EXPECT_GT(a2.z(), p.lower_ball_joint.z());
    const Vector3d axis = (p.control_arm_front_bush - p.control_arm_rear_bush).normalized();
    const auto radius = [&](const Vector3d& x) {
      return (x - p.control_arm_rear_bush).cross(axis).norm();
    };
    EXPECT_NEAR(radius(a2), radius(p.lower_ball_joint), 1e-12);
    EXPECT_NEAR((a2 - p.control_arm_rear_bush).dot(axis), (p.lower_ball_joint - p.control_arm_rear_bush).dot(axis),
                1e-12);
  }
}

TEST(SteeringAxis, MomentOfALateralForceAtTheContactPoint) {
  // C - A2 = (-0.010, 0.055, -0.150); (C - A2) x (0, Fy, 0) = (0.150 Fy, 0, -0.010 Fy);
  // e . that = (-0.085*0.150 - 0.630*0.010)/0.652035 Fy = -0.0292162 Fy (the caster trail).
  const SteeringAxisGeometry left(default_left(), Side::left);
  const auto pose = left.pose(0.0);
  const Vector3d c = left.contact_point(pose, 0.0);
  EXPECT_NEAR(moment_about_axis(pose, c, Vector3d(0, 1000.0, 0)), -1000.0 * 0.01905 / std::sqrt(0.42515), 1e-9);
  EXPECT_NEAR(moment_about_axis(pose, c, Vector3d(0, 1000.0, 0)), -29.2162, 1e-3);
  // A force along the axis or through it has no moment.
  EXPECT_NEAR(moment_about_axis(pose, c, 500.0 * pose.axis), 0.0, 1e-12);
  EXPECT_NEAR(moment_about_axis(pose, pose.lower_ball_joint + 0.3 * pose.axis, Vector3d(1, 2, 3)), 0.0, 1e-12);
}

TEST(SteeringAxis, SteeringRotatesAboutTheAxis) {
  const SteeringAxisGeometry left(default_left(), Side::left);
  const auto pose = left.pose(0.03);
  const Vector3d c0 = left.upright_point(pose, default_left().contact_patch_centre, 0.0);
  const Vector3d c1 = left.upright_point(pose, default_left().contact_patch_centre, 20 * kDeg);
  const auto along = [&](const Vector3d& x) { return (x - pose.lower_ball_joint).dot(pose.axis); };
  const auto off = [&](const Vector3d& x) { return (x - pose.lower_ball_joint).cross(pose.axis).norm(); };
  EXPECT_NEAR(along(c1), along(c0), 1e-12);
  EXPECT_NEAR(off(c1), off(c0), 1e-12);
  // Angle between the offsets about the axis is the steer angle, positive (left) about e.
  const Vector3d r0 = (c0 - pose.lower_ball_joint) - along(c0) * pose.axis;
  const Vector3d r1 = (c1 - pose.lower_ball_joint) - along(c1) * pose.axis;
  EXPECT_NEAR(std::atan2(pose.axis.dot(r0.cross(r1)), r0.dot(r1)), 20 * kDeg, 1e-12);
}

TEST(SteeringAxis, ContactIsTheLowestPointOfTheSteeredWheel) {
  // The wheel's circle (centre, radius, spin axis) turns with the upright; the ground forces act at
  // its lowest point. Check against a brute-force search over the circle, and that the point
  // differs from the design contact point carried rigidly once the wheel is steered about the
  // inclined axis (which is why the rigid point is not used).
  const SteeringAxisGeometry left(default_left(), Side::left);
  const SteeringAxisGeometry right(mirrored(default_left()), Side::right);
  for (const double arm : {-0.2, 0.0, 0.15}) {
    for (const double steer : {-0.3, 0.0, 0.07, 0.3}) {
      for (const SteeringAxisGeometry* g : {&left, &right}) {
        const auto pose = g->pose(arm);
        const auto w = g->wheel(pose, steer);
        const Vector3d rigid_c = g->upright_point(pose, g->hard_points().contact_patch_centre, steer);
        const Vector3d rigid_centre = g->upright_point(pose, g->hard_points().wheel_centre, steer);
        EXPECT_NEAR((w.centre - rigid_centre).norm(), 0.0, 1e-12);
        const double radius = (g->hard_points().wheel_centre - g->hard_points().contact_patch_centre).norm();
        // Points of the circle: centre + radius (cos t a + sin t b), a, b spanning the wheel plane.
        const Vector3d a = (rigid_c - w.centre).normalized();
        const Vector3d spin = (w.centre - rigid_c).cross(w.heading).normalized();
        const Vector3d b = spin.cross(a).normalized();
        double lowest = 1e9;
        for (int k = 0; k < 60000; ++k) {
          const double t = 2.0 * M_PI * k / 60000.0;
          lowest = std::min(lowest, (w.centre + radius * (std::cos(t) * a + std::sin(t) * b)).z());
        }
        EXPECT_NEAR(w.contact.z(), lowest, 1e-8);
        EXPECT_NEAR((w.contact - w.centre).norm(), radius, 1e-12);
        EXPECT_LE(w.contact.z(), rigid_c.z() + 1e-12);
        EXPECT_NEAR(w.heading.z(), 0.0, 1e-14);
        EXPECT_NEAR(w.lateral.dot(w.heading), 0.0, 1e-14);
        EXPECT_NEAR(w.lateral.z(), 0.0, 1e-14);
        if (std::fabs(steer) == 0.3) {
          EXPECT_GT((w.contact - rigid_c).norm(), 0.005);
        }
      }
    }
  }
  // Straight ahead at the design height: the design contact point, heading x, lateral y.
  const auto w = left.wheel(left.pose(0.0), 0.0);
  EXPECT_NEAR((w.contact - default_left().contact_patch_centre).norm(), 0.0, 1e-12);
  EXPECT_NEAR((w.heading - Vector3d::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((w.lateral - Vector3d::UnitY()).norm(), 0.0, 1e-12);
}

TEST(TieRod, LeverArmAtTheDesignPositionByHand) {
  // S - A2 = (-0.150, -0.055, 0.060); u = (0.010, 0.360, -0.005)/0.360174;
  // (S - A2) x (-u) = (0.0592075, 0.00041646, 0.1484005); e . that = 0.135575 m is the moment of a
  // unit tension on the upright; the aligning moment it supports (M_tot) is -0.135575 m per N.
  const TieRodGeometry rod(SteeringAxisGeometry(default_left(), Side::left));
  const auto axis_pose = rod.axis_geometry().pose(0.0);
  const TieRodPose p = rod.pose(axis_pose, 0.0);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(rod.length(), 0.360174, 1e-6);
  EXPECT_NEAR(p.rack_position, 0.0, 1e-12);
  EXPECT_NEAR(p.lever_arm, -0.135575, 1e-5);
  EXPECT_NEAR(moment_about_axis(axis_pose, p.outer_joint, -1000.0 * p.direction), 135.575, 1e-2);
  EXPECT_NEAR(total_moment_from_tie_rod_force(p, 1000.0), -135.575, 1e-2);
  EXPECT_NEAR(tie_rod_force_from_total_moment(p, -135.575), 1000.0, 0.1);
}

TEST(TieRod, RackPositionKeepsTheTieRodLengthAndForceRoundTrips) {
  for (Side side : {Side::left, Side::right}) {
    const auto pts = side == Side::left ? default_left() : mirrored(default_left());
    const TieRodGeometry rod(SteeringAxisGeometry(pts, side));
    for (double phi : {-6 * kDeg, 0.0, 6 * kDeg}) {
      const auto axis_pose = rod.axis_geometry().pose(phi);
      for (double steer : {-25 * kDeg, -5 * kDeg, 0.0, 12 * kDeg, 25 * kDeg}) {
        const TieRodPose p = rod.pose(axis_pose, steer);
        ASSERT_TRUE(p.valid);
        EXPECT_NEAR((p.outer_joint - p.inner_joint).norm(), rod.length(), 1e-12);
        EXPECT_NEAR(p.inner_joint.x(), pts.rack_inner_joint.x(), 0);
        EXPECT_NEAR(p.inner_joint.z(), pts.rack_inner_joint.z(), 0);
        const double force = tie_rod_force_from_total_moment(p, -87.5);
        EXPECT_NEAR(total_moment_from_tie_rod_force(p, force), -87.5, 1e-9);
      }
    }
  }
}

TEST(TieRod, SteeringLeftMovesTheRackTheSameWayOnBothSides) {
  // Steering arms behind the axis: turning left pulls the rack to the right (-y) on both sides.
  const TieRodGeometry left(SteeringAxisGeometry(default_left(), Side::left));
  const TieRodGeometry right(SteeringAxisGeometry(mirrored(default_left()), Side::right));
  const double l = left.pose(left.axis_geometry().pose(0.0), 10 * kDeg).rack_position;
  const double r = right.pose(right.axis_geometry().pose(0.0), 10 * kDeg).rack_position;
  EXPECT_LT(l, 0.0);
  EXPECT_LT(r, 0.0);
  // Mirror: the right wheel steered -delta is the left wheel steered +delta seen in the mirror.
  const auto lp = left.pose(left.axis_geometry().pose(0.02), 10 * kDeg);
  const auto rp = right.pose(right.axis_geometry().pose(0.02), -10 * kDeg);
  EXPECT_NEAR(rp.rack_position, -lp.rack_position, 1e-12);
  EXPECT_NEAR(rp.lever_arm, -lp.lever_arm, 1e-12);
}

TEST(LeverArmTable, BilinearInterpolationAndMirror) {
  const LeverArmTable t({-10 * kDeg, 10 * kDeg}, {-5 * kDeg, 5 * kDeg}, {{0.10, 0.12}, {0.14, 0.20}});
  // Centre: mean of the four corners = 0.14; (steer 5, arm -5): 0.75*0.14 + 0.25*0.10 ... by hand:
  // along steer at arm -5: 0.10 + 0.75*(0.14 - 0.10) = 0.13.
  EXPECT_NEAR(t.lookup(0.0, 0.0, Side::left).lever_arm, 0.14, 1e-12);
  EXPECT_NEAR(t.lookup(5 * kDeg, -5 * kDeg, Side::left).lever_arm, 0.13, 1e-12);
  EXPECT_FALSE(t.lookup(5 * kDeg, -5 * kDeg, Side::left).extrapolated);
  EXPECT_NEAR(t.lookup(-5 * kDeg, -5 * kDeg, Side::right).lever_arm, -0.13, 1e-12);
  const auto outside = t.lookup(30 * kDeg, 0.0, Side::left);
  EXPECT_TRUE(outside.extrapolated);
  EXPECT_NEAR(outside.lever_arm, 0.17, 1e-12);
}

TEST(LeverArmTable, RejectsABadTableWithItsKey) {
  try {
    LeverArmTable({0.0, 0.1}, {0.0, 0.1}, {{0.1, 0.1}, {0.1}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "tie_rod_lever_arm.lever_arm_m[1]: expected 2 numbers (one per arm angle), got 1");
  }
}

TEST(CornerKinematics, VerticalLoadMomentByHandAndRoundTrip) {
  // (C - A2) x (0, 0, Fz) = (0.055 Fz, 0.010 Fz, 0); e . that = (-0.085*0.055 - 0.145*0.010)/|B1 - A2| Fz.
  const CornerKinematics with(default_left(), Side::left, std::nullopt, {VerticalLoadMoment::absolute, 0.0, 0.0});
  const auto m = with.from_tie_rod_force(0.0, 0.0, 4000.0, 0.0, 0.0);
  EXPECT_NEAR(m.vertical, 4000.0 * (-0.085 * 0.055 - 0.145 * 0.010) / std::sqrt(0.42515), 1e-9);
  const double force = with.tie_rod_force(1500.0, -30.0, 4000.0, 0.1, 0.05);
  EXPECT_NEAR(with.from_tie_rod_force(force, 1500.0, 4000.0, 0.1, 0.05).tyre, -30.0, 1e-9);
  const CornerKinematics without(default_left(), Side::left);
  EXPECT_EQ(without.from_tie_rod_force(0.0, 0.0, 4000.0, 0.0, 0.0).vertical, 0.0);
}

TEST(CornerKinematics, RelativeToResetAddsBackTheResetForce) {
  // A piezo chain zeroed straight ahead at Fz_reset and arm angle phi_reset reports the tie-rod
  // force minus the force then, F_reset = m_v(0, phi_reset, Fz_reset) / l(0, phi_reset) (the wheel
  // load's moment is all the rod carries at the reset). So the absolute chain's tie-rod force for a
  // state, minus F_reset, is what the relative chain reads, and both must return the same Mz.
  const double fz_reset = 3900.0, phi_reset = 0.02;
  const CornerKinematics absolute(default_left(), Side::left, std::nullopt, {VerticalLoadMoment::absolute, 0.0, 0.0});
  const CornerKinematics relative(default_left(), Side::left, std::nullopt,
                                  {VerticalLoadMoment::relative_to_reset, fz_reset, phi_reset});
  const TieRodGeometry rod(SteeringAxisGeometry(default_left(), Side::left));
  const auto reset_pose = rod.axis_geometry().pose(phi_reset);
  const double m_reset = moment_about_axis(reset_pose, rod.axis_geometry().wheel(reset_pose, 0.0).contact,
                                           Vector3d(0.0, 0.0, fz_reset));
  EXPECT_GT(std::fabs(m_reset), 10.0);  // tens of N m: what the reset removes
  const double f_reset = m_reset / rod.pose(reset_pose, 0.0).lever_arm;
  // At the reset state the chain reads zero and the tyre moment is zero.
  EXPECT_NEAR(relative.tie_rod_force(0.0, 0.0, fz_reset, 0.0, phi_reset), 0.0, 1e-9);
  EXPECT_NEAR(relative.from_tie_rod_force(0.0, 0.0, fz_reset, 0.0, phi_reset).tyre, 0.0, 1e-9);
  double worst_moment_difference_error = 0.0;
  for (double steer : {-0.3, 0.0, 0.07, 0.2}) {
    for (double fz : {2500.0, 6000.0}) {
      const double fy = 2000.0, mz = -40.0, arm = 0.05;
      const double f_abs = absolute.tie_rod_force(fy, mz, fz, steer, arm);
      EXPECT_NEAR(relative.tie_rod_force(fy, mz, fz, steer, arm), f_abs - f_reset, 1e-9);
      const CornerMoments m = relative.from_tie_rod_force(f_abs - f_reset, fy, fz, steer, arm);
      EXPECT_NEAR(m.tyre, mz, 1e-9);
      EXPECT_NEAR(m.vertical, absolute.from_tie_rod_force(f_abs, fy, fz, steer, arm).vertical, 1e-12);
      // The older model (relative force times today's lever, minus a moment difference) errs where
      // the lever differs from the reset lever: it must not be what is computed.
      const double moment_difference = (f_abs - f_reset) * m.lever_arm - m.caster - (m.vertical - m_reset);
      worst_moment_difference_error = std::max(worst_moment_difference_error,
                                               std::fabs(moment_difference / m.axis_vertical - mz));
    }
  }
  EXPECT_GT(worst_moment_difference_error, 1.0);  // N m: the difference the force model removes
}

TEST(CornerKinematics, ResetStateIncludesTheTyresStraightAheadForces) {
  // A tyre with residual forces (left: Fy0, Mz0; the right tyre is the mirror: -Fy0, -Mz0) driving
  // straight at the reset: the chain reads zero there, and the estimator returns that Mz again.
  const double fz_reset = 4200.0, phi_reset = 0.01, fy0 = 60.0, mz0 = -12.0;
  const VerticalLoadMomentModel model{VerticalLoadMoment::relative_to_reset, fz_reset, phi_reset, fy0, mz0};
  const CornerKinematics left(default_left(), Side::left, std::nullopt, model);
  const CornerKinematics right(mirrored(default_left()), Side::right, std::nullopt, model);
  const CornerKinematics left_abs(default_left(), Side::left, std::nullopt, {VerticalLoadMoment::absolute, 0.0, 0.0});
  EXPECT_NEAR(left.tie_rod_force(fy0, mz0, fz_reset, 0.0, phi_reset), 0.0, 1e-9);
  EXPECT_NEAR(right.tie_rod_force(-fy0, -mz0, fz_reset, 0.0, phi_reset), 0.0, 1e-9);
  EXPECT_NEAR(left.from_tie_rod_force(0.0, fy0, fz_reset, 0.0, phi_reset).tyre, mz0, 1e-9);
  EXPECT_NEAR(right.from_tie_rod_force(0.0, -fy0, fz_reset, 0.0, phi_reset).tyre, -mz0, 1e-9);
  // Elsewhere the reading is the absolute chain's force minus the reset force.
  const double f_reset = left_abs.tie_rod_force(fy0, mz0, fz_reset, 0.0, phi_reset);
  EXPECT_GT(std::fabs(f_reset), 100.0);
  EXPECT_NEAR(left.tie_rod_force(2500.0, -45.0, 3000.0, 0.08, -0.1),
              left_abs.tie_rod_force(2500.0, -45.0, 3000.0, 0.08, -0.1) - f_reset, 1e-9);
}

TEST(CornerKinematics, LeverArmTableReplacesTheComputedLever) {
  // A table sampled from the computed geometry reproduces it at the grid points.
  const TieRodGeometry rod(SteeringAxisGeometry(default_left(), Side::left));
  std::vector<double> steer = {-20 * kDeg, 0.0, 20 * kDeg}, arm = {-8 * kDeg, 0.0, 8 * kDeg};
  std::vector<std::vector<double>> lever(3, std::vector<double>(3));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) lever[i][j] = rod.pose(rod.axis_geometry().pose(arm[j]), steer[i]).lever_arm;
  const LeverArmTable table(steer, arm, lever);
  const CornerKinematics left(default_left(), Side::left, table), right(mirrored(default_left()), Side::right, table);
  const CornerKinematics left_computed(default_left(), Side::left), right_computed(mirrored(default_left()), Side::right);
  for (double s : steer) {
    for (double a : arm) {
      EXPECT_NEAR(left.from_tie_rod_force(1.0, 0, 0, s, a).lever_arm,
                  left_computed.from_tie_rod_force(1.0, 0, 0, s, a).lever_arm, 1e-12);
      EXPECT_NEAR(right.from_tie_rod_force(1.0, 0, 0, -s, a).lever_arm,
                  right_computed.from_tie_rod_force(1.0, 0, 0, -s, a).lever_arm, 1e-12);
    }
  }
  EXPECT_TRUE(left.from_tie_rod_force(1.0, 0, 0, 30 * kDeg, 0.0).lever_extrapolated);
}

TEST(CornerKinematics, RememberedGeometryGivesTheSameBitsAsComputingAgain) {
  // A non-const object reuses the last few angles' geometry (held CAN signals); a const one computes
  // every call. Over held, changed, one-of-two-changed, -0.0 / 0.0 and NaN angles, both directions
  // must give the same bits.
  CornerKinematics remembering(default_left(), Side::left, std::nullopt,
                               {VerticalLoadMoment::relative_to_reset, 4500.0, 0.02, 30.0, 5.0});
  const CornerKinematics& computing = remembering;
  const double nan = std::nan("");
  const double angles[][2] = {{0.1, 0.05}, {0.1, 0.05}, {0.1, 0.06}, {0.12, 0.06}, {0.12, 0.06}, {0.0, 0.0},
                              {-0.0, 0.0}, {0.0, -0.0}, {nan, 0.02}, {nan, 0.02}, {0.3, nan}, {-0.2, -0.1},
                              // back to remembered pairs and arm angles, and past the last four
                              {0.1, 0.05}, {0.12, 0.06}, {0.3, 0.06}, {0.1, 0.06}, {0.05, 0.01}, {0.05, 0.02},
                              {0.05, 0.03}, {0.05, 0.04}, {0.05, 0.01}, {0.1, 0.05}, {0.05, 0.05}, {0.1, 0.05}};
  int i = 0;
  for (const auto& a : angles) {
    const double fy = 1000.0 + 100.0 * i, fz = 4000.0 - 50.0 * i, force = -800.0 + 30.0 * i++;
    const CornerMoments x = remembering.from_tie_rod_force(force, fy, fz, a[0], a[1]);
    const CornerMoments y = computing.from_tie_rod_force(force, fy, fz, a[0], a[1]);
    for (const auto& [u, v] : {std::pair{x.total, y.total}, {x.caster, y.caster}, {x.vertical, y.vertical},
                               {x.tyre, y.tyre}, {x.lever_arm, y.lever_arm}, {x.caster_angle, y.caster_angle},
                               {x.kingpin_angle, y.kingpin_angle}, {x.axis_vertical, y.axis_vertical}}) {
      EXPECT_EQ(std::memcmp(&u, &v, sizeof u), 0) << "steer " << a[0] << ", arm " << a[1] << ": " << u << " vs " << v;
    }
    EXPECT_EQ(x.valid, y.valid);
    const double f = remembering.tie_rod_force(fy, -30.0, fz, a[0], a[1]);
    const double g = computing.tie_rod_force(fy, -30.0, fz, a[0], a[1]);
    EXPECT_EQ(std::memcmp(&f, &g, sizeof f), 0);
  }
}
