#pragma once
// The stiff-carcass brush tyre model with parabolic pressure, pure lateral slip
// (docs/method.md section 5), and its inversion from measured forces to the friction
// potential (docs/method.md section 6). It is the thesis' tyre model: not a model of
// a real tyre's carcass compliance or residual torque (see tyre/characteristic).
//
// Sign conventions (docs/method.md section 0): alpha > 0 gives Fy > 0 (to the left);
// the aligning moment opposes the slip, Mz = -t*Fy, trail t >= 0.
//
// Every function here is noexcept and allocation-free: bad input is reported
// through the regime, never by an exception or a NaN.

#include <cstdint>

namespace tyrefric::tyre {

// Regime of a brush-model sample; the numbering is stable (it crosses into Python).
enum class BrushRegime : std::uint8_t {
  invalid_input = 0,               // non-finite value, Fz <= 0, a <= 0, C_alpha <= 0, mu <= 0
  full_adhesion = 1,               // lambda > lambda_max (or Fy too small to form t): mu not observable
  partial_sliding = 2,             // lambda_min <= lambda <= lambda_max: both mu routes valid
  full_sliding = 3,                // lambda < lambda_min: mu_potential = mu_used (Fy route), Mz route invalid
  inconsistent_sign = 4,           // t < 0: Mz does not oppose the slip; sample rejected
  trail_above_adhesion_limit = 5,  // t/a > 1/3: lambda clamped to 1, not observable
};

const char* to_string(BrushRegime regime) noexcept;

// t/a = lambda^3 / (1 + lambda + lambda^2) for the parabolic brush (docs/method.md 5).
double trail_over_length_from_adhesion(double adhesion_fraction) noexcept;

// Exact inverse of trail_over_length_from_adhesion on [0, 1/3]; inputs are clamped
// to that range (a non-finite input gives 0). Safeguarded Halley from a fitted start, to round-off.
double adhesion_from_trail(double trail_over_length) noexcept;

namespace detail {
// adhesion_from_trail and the number of evaluations of its polynomial (tests and benchmarks).
struct AdhesionSolution {
  double adhesion_fraction = 0.0;
  int iterations = 0;
};
AdhesionSolution solve_adhesion_from_trail(double trail_over_length) noexcept;
}  // namespace detail

struct BrushForwardResult {
  double fy = 0.0;                 // lateral force [N]
  double mz = 0.0;                 // aligning moment about the wheel's vertical axis [N m]
  double trail = 0.0;              // pneumatic trail t [m]
  double adhesion_fraction = 0.0;  // lambda [-]
  double transition_point = 0.0;   // x_t, adhesion from +a down to x_t [m]
  BrushRegime regime = BrushRegime::invalid_input;
};

// Forward model: mu [-], fz [N], half contact length a [m], slip angle alpha [rad],
// cornering stiffness C_alpha [N/rad]. The regime is full_adhesion at alpha = 0,
// partial_sliding for 0 < lambda < 1 and full_sliding when theta*|tan alpha| >= 1.
BrushForwardResult brush_forward(double mu, double fz, double half_length, double slip_angle,
                                 double cornering_stiffness) noexcept;

// Standard deviations of the inversion's inputs (0 = exact).
struct InversionSigma {
  double fy = 0.0;           // [N]
  double mz = 0.0;           // [N m]
  double fz = 0.0;           // [N]
  double half_length = 0.0;  // [m]
};

// Where the inversion calls mu observable (docs/method.md 6, "Regimes and validity").
struct InversionLimits {
  double adhesion_min = 0.05;      // below: full sliding
  double adhesion_max = 0.95;      // above: full adhesion, not observable
  double min_lateral_force = 1.0;  // |Fy| below this cannot form a trail [N]
};

struct BrushInversionResult {
  double adhesion_fraction = 0.0;  // lambda [-]
  double trail = 0.0;              // t = -Mz/Fy [m]
  double transition_point = 0.0;   // x_t [m]
  double mu_potential_mz = 0.0;    // thesis eq. 6.24 ("01"); 0 where the route is invalid
  double mu_potential_fy = 0.0;    // thesis eq. 6.23 ("02"); 0 where not observable
  double mu_used = 0.0;            // sqrt(Fx^2 + Fy^2)/Fz
  double mu_available = 0.0;       // mu_potential - mu_used (0 where not observable)
  double mu_potential_std = 0.0;   // first-order sigma of mu_potential; 0 where not observable
  // The same first-order sigma for the inputs' sigmas `second_sigma` (the model errors alone, in the
  // estimator) at the same solution: what a second inversion with those sigmas would report
  // (0 where that is not finite, where not observable, or without second_sigma).
  double mu_potential_second_std = 0.0;
  BrushRegime regime = BrushRegime::invalid_input;
};

// Inversion (docs/method.md 6): from Fy [N], Mz [N m], Fz [N], a [m] and Fx [N] to lambda
// and the friction potential. mu_potential_* are reported only where observable;
// the regime says which numbers carry information.
// `second_sigma` (optional) fills mu_potential_second_std without solving again.
BrushInversionResult brush_invert(double fy, double mz, double fz, double half_length, double fx,
                                  const InversionSigma& sigma,
                                  const InversionLimits& limits = InversionLimits{},
                                  const InversionSigma* second_sigma = nullptr) noexcept;

// Sensitivities at constant slip angle, as functions of the adhesion fraction
// (thesis Fig. 71): d(Fy/Fz)/d mu = 1 - 3 lambda^2 + 2 lambda^3 and
// d(|Mz|/(a Fz))/d mu = 3 lambda^2 (1 - lambda)^2, from lambda = 1 - s/mu.
struct BrushSensitivity {
  double d_fy_over_fz_d_mu = 0.0;
  double d_mz_over_afz_d_mu = 0.0;
};
BrushSensitivity brush_sensitivity(double adhesion_fraction) noexcept;

// Relative standard deviation sigma_mu/mu of the inversion, d ln mu / d x_i, at
// lambda in (0, 1): the Jacobian behind mu_potential_std.
struct LogMuJacobian {
  double d_fy = 0.0;           // [1/N]
  double d_mz = 0.0;           // [1/(N m)]
  double d_fz = 0.0;           // [1/N]
  double d_half_length = 0.0;  // [1/m]
};
LogMuJacobian brush_log_mu_jacobian(double fy, double fz, double half_length,
                                    double adhesion_fraction) noexcept;

}  // namespace tyrefric::tyre
