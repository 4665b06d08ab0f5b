#pragma once
// The tie rod between the steering-arm ball joint S (on the upright) and the inner joint R on
// the rack (docs/method.md 3, thesis 4.16-4.20): rack position from the fixed tie-rod length, the
// total moment about the steering axis produced by the measured tie-rod force, and the
// inverse (moment -> tie-rod force) used to run the geometry forwards in simulation.
// The rack moves along y only; the tie rod is a two-force member (force along S - R).
//
// Sign (deliberate, see docs/config.md): docs/method.md 3 writes M_tot = e.((S - A2) x (-F_TR u)),
// the moment of the tie-rod force on the upright. The moment M_pneu = M_tot - M_caster needs
// is the tyre's total aligning moment about the axis, which that force balances, so its sign
// is the opposite: M_tot = F_TR e.((S - A2) x u). This matches the thesis (4.3.2: in a left
// turn the left tie rod is in tension, the right one in compression); the literal formula
// would read every real sample as inconsistent_sign.
#include <Eigen/Core>

#include "tyrefric/geometry/steering_axis.hpp"

namespace tyrefric::geometry {

struct TieRodPose {
  Eigen::Vector3d outer_joint = Eigen::Vector3d::Zero();  // S [m]
  Eigen::Vector3d inner_joint = Eigen::Vector3d::Zero();  // R [m]
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();   // u = (S - R)/|S - R|
  double rack_position = 0.0;  // R_y - R0_y [m], > 0 towards +y
  double lever_arm = 0.0;      // M_tot per unit tension [m]: e . ((S - A2) x u)
  bool valid = false;          // false when S is out of the tie rod's reach of the rack line
};

class TieRodGeometry {
 public:
  // Tie-rod length from the design points |S0 - R0|; throws std::invalid_argument when it is
  // shorter than 1 cm or when the tie rod is parallel to the steering axis.
  explicit TieRodGeometry(const SteeringAxisGeometry& axis);

  // Tie rod for the upright at `pose` steered by `wheel_steer_angle` [rad].
  TieRodPose pose(const SteeringAxisPose& pose, double wheel_steer_angle) const noexcept;
  // The same with the steering rotation built once (SteeringAxisGeometry::steer_rotation).
  TieRodPose pose(const SteeringAxisPose& pose, const Eigen::Matrix3d& steer_rotation) const noexcept;

  double length() const noexcept { return length_; }  // l_TR [m]
  const SteeringAxisGeometry& axis_geometry() const noexcept { return axis_; }

 private:
  SteeringAxisGeometry axis_;
  double length_;
};

// M_tot = F_TR * lever_arm, the aligning moment about the axis the tie rod supports; tension
// F_TR > 0 pulls S towards R [N m].
double total_moment_from_tie_rod_force(const TieRodPose& pose, double tie_rod_force) noexcept;

// Inverse: the tie-rod force that balances a total moment about the steering axis [N].
// Returns 0 for an invalid pose or a vanishing lever arm (|lever| < 1 mm).
double tie_rod_force_from_total_moment(const TieRodPose& pose, double total_moment) noexcept;

}  // namespace tyrefric::geometry
