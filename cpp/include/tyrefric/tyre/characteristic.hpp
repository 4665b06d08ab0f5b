#pragma once
// A tyre characteristic: the relation between the apparent pneumatic trail
// t_app = -Mz/Fy and the utilisation u = |Fy|/(mu*Fz) that the per-wheel inversion uses
// to turn measured Fy, Mz, Fz into the friction potential (docs/method.md 6, generalised).
//
// Two kinds:
//  - brush: the ideal stiff-carcass parabolic brush (docs/method.md 5), closed form; invert()
//    is brush_invert() itself, so the outputs are identical. It needs the (effective)
//    half contact length a.
//  - table: a calibrated T(u; Fz[, mu]) for a real tyre (from a property file or bench
//    data; see docs/characteristic.md). Friction changes act to first order as a scaling
//    of the slip axis, so T depends only weakly on mu; where the calibration keeps a mu
//    axis the inversion solves mu by a bounded fixed-point iteration
//    (mu -> T(.; Fz, mu) -> u -> mu = |Fy|/(u Fz)). The table does not need a: it only
//    scales the brush-equivalent transition point it reports; sigma.half_length is unused.
//
// It is not an estimator: no filtering, no state. invert() is noexcept and allocation-free;
// construction validates and throws std::invalid_argument naming the table and the problem.

#include <cstddef>
#include <string>
#include <vector>

#include "tyrefric/tyre/brush.hpp"

namespace tyrefric::tyre {

// Neutral names for the inversion's result: the brush and the table report the same struct,
// so the estimator can swap one for the other in one place.
using InversionRegime = BrushRegime;
using InversionResult = BrushInversionResult;

// The forward model at one utilisation: the apparent trail and its derivative in u, what the
// fusion's trail-residual check compares a sample with (docs/method.md 6, "Trail residual").
struct TrailPrediction {
  double trail = 0.0;  // t_app(u; Fz, mu[, a]) [m]
  double d_du = 0.0;   // dT/du at constant Fz, mu [m]; 0 where T is flat (beyond the branch's ends)
  bool valid = false;  // false: no prediction (bad input, no branch, or below a branch whose curves rise again there)
};

// One measured or computed curve t_app(u) at one load, friction coefficient and Fy sign.
struct CharacteristicCurve {
  double load = 0.0;                  // Fz [N]
  double mu = 0.0;                    // friction coefficient of the tyre on this curve [-]
  int fy_sign = 0;                    // +1: samples with Fy > 0; -1: Fy < 0; 0: either sign
  std::vector<double> utilisation;    // u = |Fy|/(mu Fz), strictly increasing [-]
  std::vector<double> apparent_trail; // t_app = -Mz/Fy at those u [m]
  // Optional: |alpha| at those u, strictly increasing [rad] (the force curve Fy(alpha), for the
  // slip-angle split of the axle force, docs/method.md 2). Either every curve has it or none.
  std::vector<double> slip_angle;
};

struct CharacteristicTableData {
  std::string name = "characteristic table";  // names the table in error messages
  std::vector<CharacteristicCurve> curves;
  // Where |dT/du| falls below this the curve is flat: mu is not observable there [m].
  double min_slope = 1e-4;
  // The loads the table must cover (e.g. the estimator's configured wheel-load range) [N];
  // 0 and 0 = no requirement.
  double required_load_min = 0.0;
  double required_load_max = 0.0;
};

class TyreCharacteristic {
 public:
  enum class Kind { brush, table };

  // The default is today's behaviour: the ideal brush.
  TyreCharacteristic() = default;
  static TyreCharacteristic brush() { return TyreCharacteristic(); }
  // Validates: at least 4 points per curve, finite values, strictly increasing u in (0, 1.5],
  // t_app decreasing towards saturation over at least 3 points (the monotonic branch),
  // loads > 0 and distinct per mu, mu > 0, fy_sign all 0 or both +1 and -1 present with the
  // same loads, and (if given) loads covering [required_load_min, required_load_max].
  static TyreCharacteristic table(const CharacteristicTableData& data);

  Kind kind() const noexcept { return kind_; }

  // Same arguments and result as brush_invert(). For the table: the sample is not
  // observable (full_adhesion) where t_app lies above the monotonic branch (low u, where
  // the residual torque makes t_app rise) or u < 1 - adhesion_max^3; full_sliding (mu_potential
  // = mu_used) where t_app is below the branch's end or u > 1 - adhesion_min^3 (the brush's
  // lambda limits mapped through u = 1 - lambda^3); adhesion_fraction reports that
  // brush-equivalent lambda = (1 - u)^(1/3).
  InversionResult invert(double fy, double mz, double fz, double half_length, double fx,
                         const InversionSigma& sigma,
                         const InversionLimits& limits = InversionLimits{},
                         const InversionSigma* second_sigma = nullptr) const noexcept;

  // Table only (0 for the brush): T(u; Fz, mu) on the Fy-sign side `fy_sign` (+1 / -1),
  // interpolated like the inversion does (curves blended at the same relative position along
  // their monotonic branches); 0 outside the blended branch.
  double apparent_trail(double utilisation, double fz, double mu, int fy_sign = 1) const noexcept;

  // Both kinds: the predicted apparent trail at utilisation u (clamped to [0, 1]) for a tyre of
  // friction mu at load fz on the Fy-sign side `fy_sign`; `half_length` is the brush's a (unused
  // by the table). A table's branch ends hold beyond it (flat), except below a branch whose curves
  // rise again there (the residual torque): no single-valued model, invalid.
  TrailPrediction predict_trail(double utilisation, double fz, double mu, double half_length,
                                int fy_sign = 1) const noexcept;

  // Table only: the u interval of the monotonic branch at (Fz, mu, side); {0, 0} if none.
  struct Range { double lo = 0.0, hi = 0.0; };
  Range observable_utilisation(double fz, double mu, int fy_sign = 1) const noexcept;

  // Number of mu values per load (1 = the table carries no mu dependence).
  std::size_t max_mu_points() const noexcept { return max_mu_points_; }

  // True for a table whose curves carry slip angles (the force curve Fy(alpha)).
  bool has_force_curve() const noexcept { return force_curve_; }

  // With a force curve: the lateral force [N] at slip angle alpha [rad] for a tyre of friction mu
  // at load fz, signed like alpha (docs/method.md 0), on the Fy-sign side sign(alpha). Each
  // contributing curve (the same load and mu weights as the trail) is read at the slip angle its
  // own friction level c would need, alpha c / mu (friction scales the slip axis to first order,
  // exact for the brush), so F = mu Fz sum_i w_i u_i(|alpha| mu_i / mu): exact at the curves'
  // own loads and mu, and a similarity extrapolation beyond the table's mu range. Below a
  // curve's first point u rises linearly from 0; beyond its last (the force peak) it stays
  // there. 0 without a force curve or for bad input.
  double lateral_force(double slip_angle, double fz, double mu) const noexcept;

 private:
  struct Curve {
    double load, mu;
    std::vector<double> u, t, slope;  // Fritsch-Carlson monotone Hermite slopes on the branch
    std::vector<double> alpha;        // |alpha| at u (empty without a force curve) [rad]
    std::size_t first = 0;           // first index of the monotonic branch
    double lo = 0.0, hi = 0.0;        // the branch's ends u[first], u.back()
    // Equally spaced u (what `calibrate characteristic` writes): the segment is found by one
    // multiplication and checked against its neighbours, not by a binary search; 0: not equally spaced.
    double inverse_step = 0.0;
  };
  struct LoadGroup {  // curves at one load and side, sorted by mu
    double load;
    std::size_t begin, end;
  };
  struct Blend {  // up to 2 loads x 2 mu values
    const Curve* curve[4] = {nullptr, nullptr, nullptr, nullptr};
    double weight[4] = {0, 0, 0, 0};  // [0..1] at the lower load, [2..3] at the upper
    double load_weight = 0.0;         // weight of the upper load
    double load_span = 0.0;           // upper - lower load [N] (0: clamped / one load)
    double mu_rate[2] = {0.0, 0.0};   // d weight[2j+1] / d mu at each load [1] (0: mu clamped there)
    double lo = 0.0, hi = 0.0;        // blended branch ends (weighted ends of the curves)
  };

  static double curve_value(const Curve& c, double u, double* derivative) noexcept;
  Blend blend(int side, double fz, double mu) const noexcept;
  // T of the blend at u, with optionally dT/du, dT/dFz and dT/dmu (all at fixed u and the other inputs).
  static double blend_value(const Blend& b, double u, double* d_du, double* d_dfz,
                            double* d_dmu = nullptr) noexcept;
  // Where the blend's curves reach trail t, each by linear interpolation between its points, at the
  // same relative position along the branch as blend_value combines them: a start for Newton.
  static double start_utilisation(const Blend& b, double t) noexcept;
  // The joint solve of T(u; Fz, |Fy|/(u Fz)) = t from u, on the branch at every iterate (see invert()).
  struct JointSolution {
    bool solved = false;
    double u = 0.0, mu = 0.0, d_du = 0.0, d_dfz = 0.0;
  };
  JointSolution solve_joint(int side, double fy, double fz, double t, double u, double u_min) const noexcept;

  Kind kind_ = Kind::brush;
  bool split_by_sign_ = false;
  bool force_curve_ = false;
  std::size_t max_mu_points_ = 0;  // the most mu values at one load and side (0: the brush)
  std::vector<Curve> curves_;
  std::vector<LoadGroup> groups_[2];  // [0]: Fy >= 0 (or both signs), [1]: Fy < 0
};

}  // namespace tyrefric::tyre
