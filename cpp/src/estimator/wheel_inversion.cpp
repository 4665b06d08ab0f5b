#include "tyrefric/estimator/wheel_inversion.hpp"

#include <cmath>

#include "tyrefric/estimator/flags.hpp"

namespace tyrefric::estimator {
namespace {
constexpr double kUnboundedStdFraction = 0.25;  // sigma of a sample whose upper end is unbounded, of its mu [-]
}  // namespace

WheelInversion::WheelInversion(const EstimatorConfig& config)
    : adhesion_min_(config.estimator.adhesion_min), adhesion_max_(config.estimator.adhesion_max),
      min_lateral_force_(config.estimator.min_lateral_force), min_mu_used_(config.estimator.min_mu_used),
      upper_sigmas_(config.estimator.upper_bound_sigmas),
      model_upper_sigmas_(config.estimator.model_upper_bound_sigmas),
      sigma_(config.estimator.input_std), model_error_(config.estimator.model_error),
      absolute_mz_(std::hypot(config.estimator.model_error.aligning_moment, config.estimator.model_error.reset_moment)),
      characteristic_(make_characteristic(config.tyre)) {}

WheelInversion::MomentSigmas WheelInversion::sigmas(double fy, double mz) const noexcept {
  MomentSigmas s;
  // Sensor noise and model error are independent: add in quadrature (docs/method.md 6).
  s.model_fy = model_error_.lateral_force_relative * std::fabs(fy);
  s.fy = std::hypot(sigma_.lateral_force, s.model_fy);
  // Model error of Mz: relative (the characteristic's trail) and absolute (unmodelled moments, the
  // piezo reset state), all correlated from sample to sample (docs/method.md 6).
  s.model_mz = std::hypot(model_error_.trail_relative * std::fabs(mz), absolute_mz_);
  s.mz = std::hypot(sigma_.aligning_moment, s.model_mz);
  if (!std::isfinite(s.fy)) s.fy = sigma_.lateral_force;
  if (!std::isfinite(s.mz)) s.mz = sigma_.aligning_moment;
  return s;
}

TrailResidual WheelInversion::trail_residual(double fy, double mz, double fz, double half_length, double mu,
                                             double mu_std, const WheelInversionResult& sample) const noexcept {
  TrailResidual out;
  const double f = std::fabs(fy);
  if (!std::isfinite(fy) || !std::isfinite(mz) || !std::isfinite(fz) || !std::isfinite(mu) ||
      !std::isfinite(mu_std) || fz <= 0.0 || mu <= 0.0 || f < min_lateral_force_ || f / fz < min_mu_used_) {
    return out;
  }
  const double t = -mz / fy, u = f / (mu * fz);
  const tyre::TrailPrediction p = characteristic_.predict_trail(u, fz, mu, half_length, fy < 0.0 ? -1 : 1);
  if (!p.valid) return out;
  // r = t - T(u), u = |Fy|/(mu Fz), to first order: |Fy| enters t and u, Fz and mu enter u.
  const double d_f = -(t + p.d_du * u) / f, d_mz = 1.0 / f, d_fz = p.d_du * u / fz, d_mu = p.d_du * u / mu;
  // Only the brush's T depends on a (predict_trail checked a > 0 for it).
  const double d_a = characteristic_.kind() == tyre::TyreCharacteristic::Kind::brush ? -p.trail / half_length : 0.0;
  const double own = std::pow(d_mz * sample.mz_std, 2) + std::pow(d_f * sample.fy_std, 2) +
                     std::pow(d_fz * sigma_.wheel_load, 2) + std::pow(d_a * sigma_.half_length, 2);
  const double variance = own + std::pow(d_mu * mu_std, 2);
  out.predicted = p.trail;
  out.residual = t - p.trail;
  out.sensitivity = d_mu;
  out.sample_std = std::sqrt(own);
  out.model_std = std::hypot(d_mz * sample.mz_model_std, d_f * sample.fy_model_std);
  out.normalised = variance > 0.0 ? (t - p.trail) / std::sqrt(variance) : 0.0;
  out.valid = variance > 0.0 && std::isfinite(out.normalised);
  return out;
}

EstimateUpperEnd WheelInversion::estimate_upper_end(double fy, double fz, double half_length,
                                                    double trail) const noexcept {
  EstimateUpperEnd out;
  const double mz = -trail * fy;  // t = -Mz/Fy
  if (!std::isfinite(mz) || !std::isfinite(fz) || fz <= 0.0 || !(trail > 0.0)) return out;
  const tyre::InversionSigma none{0.0, 0.0, 0.0, 0.0};
  const tyre::InversionLimits limits{adhesion_min_, adhesion_max_, min_lateral_force_};
  const auto sliding = [](const tyre::InversionResult& r) {
    return (r.regime == tyre::InversionRegime::partial_sliding || r.regime == tyre::InversionRegime::full_sliding) &&
           std::isfinite(r.mu_potential_fy);
  };
  const tyre::InversionResult at = characteristic_.invert(fy, mz, fz, half_length, 0.0, none, limits);
  if (at.regime == tyre::InversionRegime::invalid_input || at.regime == tyre::InversionRegime::inconsistent_sign) {
    return out;
  }
  const double longer = mz + std::copysign(model_upper_sigmas_ * sigmas(fy, mz).model_mz, mz);
  const tyre::InversionResult up = characteristic_.invert(fy, longer, fz, half_length, 0.0, none, limits);
  out.bounded = sliding(at) && sliding(up);
  if (out.bounded) out.std = std::fmax(0.0, (up.mu_potential_fy - at.mu_potential_fy) / model_upper_sigmas_);
  return out;
}

WheelInversionResult WheelInversion::invert(double fy, double mz, double fz, double half_length) const noexcept {
  const MomentSigmas ms = sigmas(fy, mz);
  const double model_mz = ms.model_mz;
  const tyre::InversionSigma sigma{ms.fy, ms.mz, sigma_.wheel_load, sigma_.half_length};
  const tyre::InversionLimits limits{adhesion_min_, adhesion_max_, min_lateral_force_};
  // The same Jacobian with only the model errors (below), evaluated at this solution.
  const double model_fy = ms.model_fy;
  const tyre::InversionSigma model{model_fy, model_mz, 0.0, 0.0};
  const tyre::InversionResult b = characteristic_.invert(fy, mz, fz, half_length, 0.0, sigma, limits, &model);
  WheelInversionResult out;
  out.fy_std = ms.fy;
  out.mz_std = ms.mz;
  out.fy_model_std = ms.model_fy;
  out.mz_model_std = ms.model_mz;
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
    // almost flat in u: a trail k sigma longer (k = upper_bound_sigmas) may already mean "no
    // sliding at all", i.e. mu unbounded above. Such a sample is a lower bound only (upper_bounded
    // false: the fusion does not take its value; mu_potential_lower still counts); otherwise sigma
    // is at least the distance to that upper end over k (docs/method.md 6: with k = 1, at u 0.27 on
    // a true 0.95 the samples whose Mz noise was low read 0.45 +- 0.08 and made a valid 0.44).
    const double mz_longer = mz + std::copysign(upper_sigmas_ * sigma.mz, mz);
    const tyre::InversionResult up = characteristic_.invert(fy, mz_longer, fz, half_length, 0.0, sigma, limits);
    const bool bounded = up.regime == tyre::InversionRegime::partial_sliding ||
                         up.regime == tyre::InversionRegime::full_sliding;
    const double upper_std = bounded && std::isfinite(up.mu_potential_fy)
                                 ? (up.mu_potential_fy - b.mu_potential_fy) / upper_sigmas_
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
