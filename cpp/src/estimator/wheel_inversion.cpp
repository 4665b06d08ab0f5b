#include "tyrefric/estimator/wheel_inversion.hpp"

#include <cmath>

#include "tyrefric/estimator/flags.hpp"

namespace tyrefric::estimator {
namespace {
constexpr double kUpperSigmas = 1.0;  // how much longer a trail the upper end of a sample's mu allows
constexpr double kUnboundedStdFraction = 0.25;  // sigma of a sample whose upper end is unbounded, of its mu [-]
}  // namespace

WheelInversion::WheelInversion(const EstimatorConfig& config)
    : adhesion_min_(config.estimator.adhesion_min), adhesion_max_(config.estimator.adhesion_max),
      min_lateral_force_(config.estimator.min_lateral_force), min_mu_used_(config.estimator.min_mu_used),
      sigma_(config.estimator.input_std), model_error_(config.estimator.model_error),
      absolute_mz_(std::hypot(config.estimator.model_error.aligning_moment, config.estimator.model_error.reset_moment)),
      characteristic_(make_characteristic(config.tyre)) {}

WheelInversionResult WheelInversion::invert(double fy, double mz, double fz, double half_length) const noexcept {
  // Sensor noise and model error are independent: add in quadrature (docs/method.md 6).
  const double sigma_fy = std::hypot(sigma_.lateral_force, model_error_.lateral_force_relative * std::fabs(fy));
  // Model error of Mz: relative (the characteristic's trail) and absolute (unmodelled moments, the
  // piezo reset state), all correlated from sample to sample (docs/method.md 6).
  const double model_mz = std::hypot(model_error_.trail_relative * std::fabs(mz), absolute_mz_);
  const double sigma_mz = std::hypot(sigma_.aligning_moment, model_mz);
  const tyre::InversionSigma sigma{std::isfinite(sigma_fy) ? sigma_fy : sigma_.lateral_force,
                                   std::isfinite(sigma_mz) ? sigma_mz : sigma_.aligning_moment, sigma_.wheel_load,
                                   sigma_.half_length};
  const tyre::InversionLimits limits{adhesion_min_, adhesion_max_, min_lateral_force_};
  // The same Jacobian with only the model errors (below), evaluated at this solution.
  const double model_fy = model_error_.lateral_force_relative * std::fabs(fy);
  const tyre::InversionSigma model{model_fy, model_mz, 0.0, 0.0};
  const tyre::InversionResult b = characteristic_.invert(fy, mz, fz, half_length, 0.0, sigma, limits, &model);
  WheelInversionResult out;
  out.adhesion_fraction = b.adhesion_fraction;
  out.trail = b.trail;
  out.transition_point = b.transition_point;
  out.mu_potential_mz = b.mu_potential_mz;
  out.mu_potential_fy = b.mu_potential_fy;
  out.mu_used = b.mu_used;
  out.mu_used_std = fz > 0.0 && std::isfinite(fz) ? sigma.fy / fz : 0.0;
  switch (b.regime) {
    case tyre::InversionRegime::invalid_input: out.flags |= bit(Flag::input_out_of_range); break;
    case tyre::InversionRegime::full_adhesion: out.flags |= bit(Flag::insufficient_excitation); break;
    case tyre::InversionRegime::full_sliding: out.flags |= bit(Flag::full_sliding); break;
    case tyre::InversionRegime::inconsistent_sign: out.flags |= bit(Flag::inconsistent_sign); break;
    case tyre::InversionRegime::trail_above_adhesion_limit: out.flags |= bit(Flag::trail_above_adhesion_limit); break;
    case tyre::InversionRegime::partial_sliding: break;
  }
  if (b.mu_used < min_mu_used_) out.flags |= bit(Flag::insufficient_excitation);
  const bool regime_ok = b.regime == tyre::InversionRegime::partial_sliding || b.regime == tyre::InversionRegime::full_sliding;
  out.observable = regime_ok && (out.flags & kBlockingFlags) == 0;
  if (out.observable) {
    // With lambda solved exactly both routes agree; the Fy route is the better conditioned one
    // and the only valid one in full sliding (docs/method.md 6).
    out.mu_potential = b.mu_potential_fy;
    out.mu_potential_std = b.mu_potential_std;
    // The linearised sigma is blind to the curvature near full adhesion, where the trail is
    // almost flat in u: a trail 1 sigma longer may already mean "no sliding at all", i.e. mu
    // unbounded above. Such a sample is a lower bound only (upper_bounded false: the fusion does
    // not take its value; mu_potential_lower still counts); otherwise sigma is at least the
    // distance to that upper end (docs/method.md 6, measured: at u 0.3 on a true 0.94 the
    // samples read 0.48 +- 0.14, their upper end unbounded half of the time).
    const double mz_longer = mz + std::copysign(kUpperSigmas * sigma.mz, mz);
    const tyre::InversionResult up = characteristic_.invert(fy, mz_longer, fz, half_length, 0.0, sigma, limits);
    const bool bounded = up.regime == tyre::InversionRegime::partial_sliding ||
                         up.regime == tyre::InversionRegime::full_sliding;
    const double upper_std = bounded && std::isfinite(up.mu_potential_fy)
                                 ? (up.mu_potential_fy - b.mu_potential_fy) / kUpperSigmas
                                 : kUnboundedStdFraction * b.mu_potential_fy;
    out.mu_potential_std = std::fmax(out.mu_potential_std, upper_std);
    out.upper_bounded = bounded && std::isfinite(up.mu_potential_fy);
    // The same Jacobian with only the model errors: the part of sigma that is the same on the next
    // sample (a wrong split or trail stays wrong), which the fusion keeps as a floor.
    if (model_fy > 0.0 || model_mz > 0.0) {
      // The upper end's share that is model error: its sigma scaled by the model part of sigma_Mz.
      const double upper_model = out.upper_bounded && sigma.mz > 0.0 ? upper_std * model_mz / sigma.mz : 0.0;
      const double m = b.mu_potential_second_std;
      out.mu_potential_model_std = std::isfinite(m) ? std::fmax(m, upper_model) : out.mu_potential_std;
    }
  }
  return out;
}

}  // namespace tyrefric::estimator
