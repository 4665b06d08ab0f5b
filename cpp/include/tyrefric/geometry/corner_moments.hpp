#pragma once
// The moment balance about one front wheel's steering axis (docs/method.md 3): the tie-rod force
// gives the total moment M_tot; the lateral force at the contact point gives M_caster; the
// vertical-load ("jacking") term as the tie-rod chain sees it; the rest is the tyre's own aligning moment,
// M_pneu = Mz e_z. Used both ways: measured tie-rod force -> Mz (estimator) and tyre forces
// -> tie-rod force (simulation), so the two can never disagree.
#include <cstdint>
#include <optional>

#include "tyrefric/geometry/lever_arm_table.hpp"
#include "tyrefric/geometry/steering_axis.hpp"
#include "tyrefric/geometry/tie_rod.hpp"

namespace tyrefric::geometry {

// What the tie-rod chain measures of the wheel load's moment about the steering axis,
// m_v(steer, arm, Fz) = e . ((C - A2) x Fz e_z) (docs/method.md 3):
//   none              - ignored (the thesis);
//   absolute          - all of it (a strain-gauge chain: zero is zero force);
//   relative_to_reset - a piezo chain with a charge amplifier, zeroed at its reset while driving
//                       straight at Fz_reset: it measures the tie-rod FORCE relative to the force
//                       then, F_reset = M_reset / l(0, arm_reset), where M_reset is the moment the
//                       rod carried at the reset: m_v(0, arm_reset, Fz_reset) plus the tyre's own
//                       straight-ahead forces (residual Fy0 and Mz0 of conicity and ply steer,
//                       10-15 N m on a real tyre). The force is added back before the lever
//                       multiplies it and the absolute m_v is subtracted; subtracting a moment
//                       difference instead is wrong by F_reset (l(steer, arm) - l(0, arm_reset)).
enum class VerticalLoadMoment : std::uint8_t { none, absolute, relative_to_reset };

struct VerticalLoadMomentModel {
  VerticalLoadMoment mode = VerticalLoadMoment::none;
  double reset_load = 0.0;       // Fz at the reset [N] (relative_to_reset)
  double reset_arm_angle = 0.0;  // control-arm angle at that load [rad]
  // The LEFT tyre's straight-ahead forces at the reset (the right tyre is its mirror: -Fy0, -Mz0).
  double reset_lateral_force = 0.0;    // Fy0 [N]
  double reset_aligning_moment = 0.0;  // Mz0 [N m]
};

struct CornerMoments {
  double total = 0.0;           // M_tot about the steering axis [N m] (with the reset force added back)
  double caster = 0.0;          // M_caster, Fy at the contact point along the wheel's lateral [N m]
  double vertical = 0.0;        // m_v, Fz at the contact point (0 for VerticalLoadMoment::none) [N m]
  double pneumatic = 0.0;       // M_pneu = M_tot - M_caster - M_vertical [N m]
  double tyre = 0.0;            // Mz = M_pneu / e_z, about the wheel's vertical axis [N m]
  double lever_arm = 0.0;       // tie-rod lever used [m]
  double caster_angle = 0.0;    // [rad]
  double kingpin_angle = 0.0;   // [rad]
  double axis_vertical = 1.0;   // e_z of the steering axis [-]
  bool lever_extrapolated = false;  // lever table clamped
  bool valid = false;           // geometry defined (tie rod reaches the rack, lever and e_z usable)
};

class CornerKinematics {
 public:
  // `lever_arm_table` (left-wheel table, mirrored for the right) replaces the computed lever.
  CornerKinematics(const SuspensionHardPoints& points, Side side,
                   std::optional<LeverArmTable> lever_arm_table = std::nullopt,
                   VerticalLoadMomentModel vertical_load_moment = {});

  // Throws std::invalid_argument if the lever at the reset state is unusable (relative_to_reset).
  // Measured tie-rod force [N, tension > 0, as the chain reports it] -> moments, for a wheel with lateral force fy [N] and
  // load fz [N] at wheel steer angle [rad] and arm angle [rad].
  //
  // On a non-const object both directions remember the geometry (pose, wheel, lever; not the
  // forces) of the last few angle pairs, and the pose of the last few arm angles, and reuse them
  // when the angles are bit for bit the same: the same numbers, computed once. Quantised CAN
  // signals, held between frames or dithering between two codes, repeat a handful of values (on
  // a simulated drive 95 % of arm angles and 74 % of angle pairs are among the last four). A
  // const object computes every call, so sharing one between threads stays safe.
  CornerMoments from_tie_rod_force(double tie_rod_force, double fy, double fz, double wheel_steer_angle,
                                   double arm_angle) const noexcept;
  CornerMoments from_tie_rod_force(double tie_rod_force, double fy, double fz, double wheel_steer_angle,
                                   double arm_angle) noexcept;

  // Simulation direction: the tie-rod force [N] that balances Fy [N], the tyre's Mz [N m] and Fz [N].
  // Returns 0 where the geometry is undefined (see CornerMoments::valid via from_tie_rod_force).
  double tie_rod_force(double fy, double mz, double fz, double wheel_steer_angle, double arm_angle) const noexcept;
  double tie_rod_force(double fy, double mz, double fz, double wheel_steer_angle, double arm_angle) noexcept;

  const SteeringAxisGeometry& axis() const noexcept { return rod_.axis_geometry(); }
  const TieRodGeometry& tie_rod() const noexcept { return rod_; }
  const VerticalLoadMomentModel& vertical_load_moment() const noexcept { return vertical_; }

 private:
  // Everything of the moment balance that depends on the two angles only.
  struct AngleGeometry {
    SteeringAxisPose pose;
    WheelPose wheel;
    double lever_arm = 0.0;
    bool lever_valid = false;
    bool lever_extrapolated = false;
  };
  // Adds the steered part (wheel, lever) to `g`, whose pose is axis().pose(arm_angle).
  void add_steer(AngleGeometry& g, double wheel_steer_angle, double arm_angle) const noexcept;
  const AngleGeometry& remembered(double wheel_steer_angle, double arm_angle) noexcept;
  CornerMoments external_moments(const AngleGeometry& g, double fy, double fz) const noexcept;
  CornerMoments with_tie_rod_force(CornerMoments m, double tie_rod_force) const noexcept;
  double balancing_force(const CornerMoments& m, double mz) const noexcept;

  // The last angles (their bits: -0.0 is not 0.0 here) and what they gave, replaced in turn.
  static constexpr int kRemembered = 4;
  struct RememberedPose {
    std::uint64_t arm_bits = 0;
    bool known = false;
    SteeringAxisPose pose;
  };
  struct RememberedGeometry {
    std::uint64_t arm_bits = 0, steer_bits = 0;
    bool known = false;
    AngleGeometry geometry;
  };
  RememberedPose poses_[kRemembered];
  RememberedGeometry geometries_[kRemembered];
  int next_pose_ = 0, next_geometry_ = 0;

  TieRodGeometry rod_;
  std::optional<LeverArmTable> lever_table_;
  VerticalLoadMomentModel vertical_;
  double lever_arm(const SteeringAxisPose& pose, const Eigen::Matrix3d& steer_rotation, double wheel_steer_angle,
                   double arm_angle, bool* valid, bool* extrapolated) const noexcept;

  double reset_tie_rod_force_ = 0.0;  // true tie-rod force at the piezo reset (relative_to_reset) [N]
};

}  // namespace tyrefric::geometry
