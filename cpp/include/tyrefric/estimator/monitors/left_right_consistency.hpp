#pragma once
// Left/right consistency of the two front wheels' friction potential. On a homogeneous surface
// both wheels' per-sample mu_potential agree; a persistent disagreement is either a mu-split (a
// real surface difference) or a sensor fault on one side. The monitor tells them apart as far as
// the signals allow, with the one physical constraint that ties the two wheels together:
//
// Both front tyres share the slip angle alpha_F and the same bristle stiffness c_p. In the brush
// model (docs/method.md 5) lambda = 1 - theta |tan alpha| with theta = 2 c_p a^2 / (3 mu Fz), so with
// mu Fz = Fy / (1 - lambda^3) every wheel obeys
//     K = Fy / ((1 + lambda + lambda^2) a^2) = (2/3) c_p |tan alpha|,
// on any surface. The estimator splits the axle force by load (thesis 6.6), which is wrong on a
// mu-split, so the monitor re-splits it: it finds the split Fy_fl + Fy_fr = Fy_F (the lateral-force
// balance from ay and the yaw acceleration) at which both wheels, each with its own measured
// aligning moment, have the same K (K rises with the wheel's share, so the split is unique), and
// compares that common K with the value the kinematic slip angle predicts, (2/3) c_p |tan alpha_F|.
// A real mu-split satisfies it; a one-sided bias of the aligning moment (tie-rod offset, a wrong
// load) makes the two wheels' shares imply a different tyre stiffness, i.e. it is inconsistent.
// c_p starts from the configuration and is learned while the wheels agree.
//
// Limits (said plainly): the test is only as sharp as alpha_F and c_p are known (a few percent);
// small biases look like a mild mu-split. A disagreement that cannot be classified (slip angle too
// small, no valid aligning moments) is reported as inconsistent: an unexplained disagreement is
// treated as a fault, not as a surface.
#include "tyrefric/estimator/monitors/debounce.hpp"
#include "tyrefric/estimator/monitors/low_pass_gain.hpp"
#include "tyrefric/estimator/monitors/monitors_config.hpp"

namespace tyrefric::estimator::monitors {

// One wheel's sample as the estimator computed it (split by load).
struct WheelFrictionSample {
  bool valid = false;          // the per-sample mu is usable (no blocking flag)
  double mu_potential = 0.0;   // per-sample friction potential [-]
  double fy = 0.0;             // lateral force, split by load [N]
  double mz = 0.0;             // tyre aligning moment [N m]
  double fz = 0.0;             // wheel load [N]
  double half_length = 0.0;    // a [m]
  double adhesion_fraction = 0.0;  // lambda from the inversion [-]
};

enum class LeftRightVerdict : unsigned char { agree, mu_split, inconsistent };

struct LeftRightStatus {
  double mu_left = 0.0, mu_right = 0.0;  // filtered per-sample mu [-]
  bool disagreement = false;             // persistent |mu_left - mu_right| above the threshold
  bool mu_split = false;                 // disagreement consistent with the force balance
  bool inconsistent = false;             // disagreement not explained by a surface difference
  bool classified = false;               // this sample's classification test could be evaluated
  double stiffness_ratio = 0.0;          // K (re-split) / K (from alpha_F), 1 = consistent [-]
  double split_left = 0.0;               // left share of Fy_F after the re-split [-]
  double bristle_stiffness = 0.0;        // current c_p [N/m^2]
};

class LeftRightConsistencyMonitor {
 public:
  // adhesion_min: lambda below which the inversion calls a wheel fully sliding [-].
  LeftRightConsistencyMonitor(const LeftRightConsistencyConfig& config, double adhesion_min) noexcept;

  // fy_front: Fy_F from the bicycle model [N]; slip_angle_front: kinematic alpha_F [rad].
  LeftRightStatus update(double dt, const WheelFrictionSample& left, const WheelFrictionSample& right,
                         double fy_front, double slip_angle_front) noexcept;
  void reset() noexcept;

  // The re-split test on one sample, exposed for tests: ratio of the common K to the predicted K,
  // or a negative value when it cannot be evaluated. `split_left` receives the left share.
  double stiffness_ratio(double mz_left, double a_left, double mz_right, double a_right, double fy_front,
                         double slip_angle_front, double* split_left) const noexcept;

 private:
  LeftRightConsistencyConfig config_;
  LowPassGain filter_gain_, score_gain_, learn_gain_;
  double adhesion_min_;
  double mu_[2] = {0.0, 0.0}, age_[2] = {1e300, 1e300};
  bool seen_[2] = {false, false};
  double bristle_stiffness_;
  double consistency_score_ = 0.0;  // low-passed 1 (consistent) / 0 (inconsistent) while disagreeing
  bool ever_classified_ = false, was_disagreeing_ = false;
  Debounce debounce_;
  LeftRightStatus status_;
};

}  // namespace tyrefric::estimator::monitors
