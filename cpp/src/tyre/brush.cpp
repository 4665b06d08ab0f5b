#include "tyrefric/tyre/brush.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace tyrefric::tyre {
namespace {

constexpr double kMaxTrailOverLength = 1.0 / 3.0;  // t/a at lambda = 1 (docs/method.md 5)

bool finite(double v) noexcept { return std::isfinite(v); }

// Finite inputs can still overflow (e.g. Fz = 1e-300): such a sample is invalid input,
// never a result with an infinity in it.
BrushForwardResult checked(const BrushForwardResult& r) noexcept {
  const bool ok = finite(r.fy) && finite(r.mz) && finite(r.trail) && finite(r.adhesion_fraction) &&
                  finite(r.transition_point);
  return ok ? r : BrushForwardResult{};
}

BrushInversionResult checked(const BrushInversionResult& r) noexcept {
  const bool ok = finite(r.adhesion_fraction) && finite(r.trail) && finite(r.transition_point) &&
                  finite(r.mu_potential_mz) && finite(r.mu_potential_fy) && finite(r.mu_used) &&
                  finite(r.mu_available) && finite(r.mu_potential_std);
  return ok ? r : BrushInversionResult{};
}

// k = (3 lambda^2 / (1 - lambda^3)) * d lambda / d rho, finite on [0, 1).
double log_mu_per_rho(double adhesion_fraction) noexcept {
  const double l = adhesion_fraction;
  return 3.0 * (1.0 + l + l * l) / ((1.0 - l) * (3.0 + 2.0 * l + l * l));
}

}  // namespace

const char* to_string(BrushRegime regime) noexcept {
  switch (regime) {
    case BrushRegime::invalid_input: return "invalid_input";
    case BrushRegime::full_adhesion: return "full_adhesion";
    case BrushRegime::partial_sliding: return "partial_sliding";
    case BrushRegime::full_sliding: return "full_sliding";
    case BrushRegime::inconsistent_sign: return "inconsistent_sign";
    case BrushRegime::trail_above_adhesion_limit: return "trail_above_adhesion_limit";
  }
  return "unknown";
}

double trail_over_length_from_adhesion(double adhesion_fraction) noexcept {
  if (!finite(adhesion_fraction)) return 0.0;
  const double l = std::clamp(adhesion_fraction, 0.0, 1.0);
  return l * l * l / (1.0 + l + l * l);
}

namespace {
// cbrt to about 1e-13 (relative), for the solver's start only: the exponent divided by three in
// the bits (within 3.2 %), then two Halley steps on y^3 = x (cubic convergence: 3e-5, then
// round-off; a fraction of libm's cbrt). Positive normal x well above the underflow limit; the
// caller uses std::cbrt otherwise.
double rough_cbrt(double x) noexcept {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = bits / 3 + 0x2A9F7893782DA1CEull;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int i = 0; i < 2; ++i) {
    const double y3 = y * y * y;
    y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
  }
  return y;
}
}  // namespace

namespace detail {
AdhesionSolution solve_adhesion_from_trail(double trail_over_length) noexcept {
  if (!finite(trail_over_length) || trail_over_length <= 0.0) return {0.0, 0};
  if (trail_over_length >= kMaxTrailOverLength) return {1.0, 0};
  const double rho = trail_over_length;
  // Root of p(l) = l^3 - rho (1 + l + l^2) on [0, 1]: p(0) = -rho < 0, p(1) = 1 - 3 rho > 0,
  // and p has exactly one root there because t/a is monotonic in lambda.
  // Start: l = s cbrt(1 + l + l^2) with s = cbrt(rho), i.e. l = s + s^2 q(s) with q(0) = 1/3;
  // q is a degree-6 fit (weighted least squares towards minimax on s in [0, cbrt(1/3)]) within
  // 5.3e-9 of the root, relative, on the whole interval. One Halley step (cubic convergence,
  // error constant about 1.3 relative) then lands below round-off, so the loop usually ends
  // after one evaluation; the safeguarded loop stays for any input the fit misjudges.
  constexpr double kQ[7] = {0.33333387756414906, 0.33331570262024207, 0.09895167111275732, 0.0773212066515141,
                            0.0018463789490316546, 0.004969127548813873, -0.010580505170477154};
  // A Halley step this small (relative) leaves an error of order 1.3 times its cube: below round-off.
  constexpr double kStepTolerance = 1e-6;
  const double s = rho > 1e-290 ? rough_cbrt(rho) : std::cbrt(rho);
  const double q = kQ[0] + s * (kQ[1] + s * (kQ[2] + s * (kQ[3] + s * (kQ[4] + s * (kQ[5] + s * kQ[6])))));
  double l = std::min(1.0, s + s * s * q);
  double lo = 0.0, hi = 1.0;
  int iter = 0;
  while (iter < 100) {
    ++iter;
    const double p = l * l * l - rho * (1.0 + l + l * l);
    if (p == 0.0) break;
    if (p < 0.0) lo = l; else hi = l;
    const double dp = 3.0 * l * l - rho * (1.0 + 2.0 * l);
    double next = 0.5 * (lo + hi);
    if (dp > 0.0) {
      // Halley: l - 2 p p' / (2 p'^2 - p p''); plain Newton where that denominator is not positive.
      const double denominator = 2.0 * dp * dp - p * (6.0 * l - 2.0 * rho);
      next = denominator > 0.0 ? l - 2.0 * p * dp / denominator : l - p / dp;
      // Converged: tested before the bracket safeguard, since a step to within round-off of the
      // root can land on (or just beyond) the bracket end that this very step has set.
      if (std::fabs(next - l) <= kStepTolerance * l) {
        l = next;
        break;
      }
    }
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // keep the step inside the bracket
    if (next == l) break;  // the bracket has shrunk to round-off
    l = next;
  }
  return {std::clamp(l, 0.0, 1.0), iter};
}
}  // namespace detail

double adhesion_from_trail(double trail_over_length) noexcept {
  return detail::solve_adhesion_from_trail(trail_over_length).adhesion_fraction;
}

namespace {
BrushForwardResult forward_unchecked(double mu, double fz, double half_length, double slip_angle,
                                     double cornering_stiffness) noexcept {
  BrushForwardResult out;
  if (!finite(mu) || !finite(fz) || !finite(half_length) || !finite(slip_angle) ||
      !finite(cornering_stiffness) || mu <= 0.0 || fz <= 0.0 || half_length <= 0.0 ||
      cornering_stiffness <= 0.0) {
    return out;  // invalid_input, all zeros
  }
  const double a = half_length;
  const double sign = (slip_angle > 0.0) ? 1.0 : (slip_angle < 0.0 ? -1.0 : 0.0);
  const double theta = cornering_stiffness / (3.0 * mu * fz);  // docs/method.md 5
  constexpr double kHalfPi = 1.5707963267948966;
  const double abs_alpha = std::fabs(slip_angle);
  const double slip = (abs_alpha >= kHalfPi) ? INFINITY : theta * std::tan(abs_alpha);
  if (slip >= 1.0) {
    out.adhesion_fraction = 0.0;
    out.fy = sign * mu * fz;
    out.mz = 0.0;
    out.trail = 0.0;
    out.transition_point = a;
    out.regime = BrushRegime::full_sliding;
    return out;
  }
  const double l = 1.0 - slip;
  const double l3 = l * l * l;
  out.adhesion_fraction = l;
  out.fy = sign * mu * fz * (1.0 - l3);
  out.mz = -sign * mu * fz * a * l3 * (1.0 - l);
  out.trail = a * l3 / (1.0 + l + l * l);
  out.transition_point = a * (1.0 - 2.0 * l);
  out.regime = (sign == 0.0) ? BrushRegime::full_adhesion : BrushRegime::partial_sliding;
  return out;
}
}  // namespace

BrushForwardResult brush_forward(double mu, double fz, double half_length, double slip_angle,
                                 double cornering_stiffness) noexcept {
  return checked(forward_unchecked(mu, fz, half_length, slip_angle, cornering_stiffness));
}

LogMuJacobian brush_log_mu_jacobian(double fy, double fz, double half_length,
                                    double adhesion_fraction) noexcept {
  LogMuJacobian j;
  const double l = adhesion_fraction;
  if (!(l >= 0.0 && l < 1.0) || fy == 0.0 || fz == 0.0 || half_length == 0.0) return j;
  const double k = log_mu_per_rho(l);
  const double k_rho = 3.0 * l * l * l / ((1.0 - l) * (3.0 + 2.0 * l + l * l));
  j.d_fy = (1.0 - k_rho) / fy;
  j.d_mz = -k / (fy * half_length);
  j.d_fz = -1.0 / fz;
  j.d_half_length = -k_rho / half_length;
  return j;
}

namespace {
// A non-finite second sigma reads 0: what checked() made of a second inversion that produced it.
double finite_or_zero(double v) noexcept { return finite(v) ? v : 0.0; }

BrushInversionResult invert_unchecked(double fy, double mz, double fz, double half_length, double fx,
                                      const InversionSigma& sigma, const InversionLimits& limits,
                                      const InversionSigma* second_sigma) noexcept {
  BrushInversionResult out;
  if (!finite(fy) || !finite(mz) || !finite(fz) || !finite(half_length) || !finite(fx) ||
      fz <= 0.0 || half_length <= 0.0) {
    return out;  // invalid_input, all zeros
  }
  const double a = half_length;
  // docs/method.md 6 step 4; hypot(0, fy) is |fy| exactly, without the libm call.
  out.mu_used = (fx == 0.0 ? std::fabs(fy) : std::hypot(fx, fy)) / fz;
  if (std::fabs(fy) < limits.min_lateral_force) {
    out.adhesion_fraction = 1.0;
    out.transition_point = -a;
    out.regime = BrushRegime::full_adhesion;
    return out;
  }
  out.trail = -mz / fy;
  if (out.trail < 0.0) {
    out.regime = BrushRegime::inconsistent_sign;
    return out;
  }
  const double rho = out.trail / a;
  if (rho > kMaxTrailOverLength) {
    out.adhesion_fraction = 1.0;
    out.transition_point = -a;
    out.regime = BrushRegime::trail_above_adhesion_limit;
    return out;
  }
  const double l = adhesion_from_trail(rho);
  out.adhesion_fraction = l;
  out.transition_point = a * (1.0 - 2.0 * l);
  if (l > limits.adhesion_max) {
    out.regime = BrushRegime::full_adhesion;
    return out;
  }
  if (l < limits.adhesion_min) {
    // At the limit the whole force is the potential (docs/method.md 6); Fy route only.
    out.regime = BrushRegime::full_sliding;
    out.mu_potential_fy = out.mu_used;
    out.mu_available = 0.0;
    const auto std_for = [&](const InversionSigma& s) noexcept {
      return out.mu_used * std::hypot(s.fy / fy, s.fz / fz);
    };
    out.mu_potential_std = std_for(sigma);
    if (second_sigma) out.mu_potential_second_std = finite_or_zero(std_for(*second_sigma));
    return out;
  }
  const double l3 = l * l * l;
  out.regime = BrushRegime::partial_sliding;
  out.mu_potential_mz = std::fabs(mz) / (a * fz * l3 * (1.0 - l));  // thesis eq. 6.24
  out.mu_potential_fy = std::fabs(fy) / (fz * (1.0 - l3));          // thesis eq. 6.23
  out.mu_available = out.mu_potential_fy - out.mu_used;
  const LogMuJacobian j = brush_log_mu_jacobian(fy, fz, a, l);
  const auto std_for = [&](const InversionSigma& s) noexcept {
    const double rel = std::sqrt(std::pow(j.d_fy * s.fy, 2) + std::pow(j.d_mz * s.mz, 2) +
                                 std::pow(j.d_fz * s.fz, 2) + std::pow(j.d_half_length * s.half_length, 2));
    return out.mu_potential_fy * rel;
  };
  out.mu_potential_std = std_for(sigma);
  if (second_sigma) out.mu_potential_second_std = finite_or_zero(std_for(*second_sigma));
  if (!finite(out.mu_potential_std)) {  // only at lambda -> 1 in round-off: not observable
    out = BrushInversionResult{};
    out.adhesion_fraction = l;
    out.regime = BrushRegime::full_adhesion;
  }
  return out;
}
}  // namespace

BrushInversionResult brush_invert(double fy, double mz, double fz, double half_length, double fx,
                                  const InversionSigma& sigma,
                                  const InversionLimits& limits, const InversionSigma* second_sigma) noexcept {
  return checked(invert_unchecked(fy, mz, fz, half_length, fx, sigma, limits, second_sigma));
}

BrushSensitivity brush_sensitivity(double adhesion_fraction) noexcept {
  BrushSensitivity s;
  if (!finite(adhesion_fraction)) return s;
  const double l = std::clamp(adhesion_fraction, 0.0, 1.0);
  s.d_fy_over_fz_d_mu = 1.0 - 3.0 * l * l + 2.0 * l * l * l;
  s.d_mz_over_afz_d_mu = 3.0 * l * l * (1.0 - l) * (1.0 - l);
  return s;
}

}  // namespace tyrefric::tyre
