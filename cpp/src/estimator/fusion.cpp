#include "tyrefric/estimator/fusion.hpp"

#include <algorithm>
#include <cmath>

namespace tyrefric::estimator {
namespace {
constexpr double kMaxVariance = 100.0;   // sigma 10: beyond any friction coefficient, keeps numbers finite
constexpr double kMaxGainPerStep = 0.9;  // the gain floor never makes a single sample dominate
}  // namespace

FrictionFusion::FrictionFusion(const FusionConfig& config) noexcept
    : config_(config), mean_(config.initial_mu), variance_(config.initial_std * config.initial_std) {}

void FrictionFusion::reset() noexcept {
  mean_ = config_.initial_mu;
  variance_ = config_.initial_std * config_.initial_std;
  time_since_update_ = gated_time_ = gated_sum_ = gated_weight_ = 0.0;
  model_std_ = 0.0;
}

double FrictionFusion::std() const noexcept { return std::sqrt(variance_ + model_std_ * model_std_); }

void FrictionFusion::raise_to(double lower_bound) noexcept {
  if (std::isfinite(lower_bound) && lower_bound > mean_) mean_ = lower_bound;
}

FusionOutcome FrictionFusion::step(double dt, bool has_measurement, double mu, double sigma,
                                   double model_sigma) noexcept {
  if (!(dt >= 0.0) || !std::isfinite(dt)) dt = 0.0;
  const double q = config_.process_noise_per_sqrt_s;
  variance_ = std::min(variance_ + q * q * dt, kMaxVariance);  // random-walk prediction
  time_since_update_ = std::min(time_since_update_ + dt, 1e9);
  if (!has_measurement || !std::isfinite(mu) || !std::isfinite(sigma)) return FusionOutcome::predicted_only;

  const double s = std::max(sigma, std::max(config_.min_std, 1e-6));
  const double r = s * s;
  // Gain floor of a first-order follower with time constant follow_time/3.
  const double kappa = std::min(kMaxGainPerStep, -std::expm1(-3.0 * dt / config_.follow_time_s));
  variance_ = std::max(variance_, kappa / (1.0 - kappa) * r);

  const double innovation = mu - mean_;
  const double gate = config_.outlier_gate_sigma;
  if (innovation * innovation > gate * gate * (variance_ + r)) {
    gated_time_ += dt;
    gated_sum_ += mu / r;
    gated_weight_ += 1.0 / r;
    if (gated_time_ < 0.5 * config_.follow_time_s) return FusionOutcome::rejected;
    mean_ = gated_sum_ / gated_weight_;  // a persistent jump beyond the gate: restart there
    variance_ = r;
    model_std_ = std::isfinite(model_sigma) ? std::min(std::max(model_sigma, 0.0), s) : 0.0;
    gated_time_ = gated_sum_ = gated_weight_ = 0.0;
    time_since_update_ = 0.0;
    return FusionOutcome::reacquired;
  }
  gated_time_ = gated_sum_ = gated_weight_ = 0.0;
  const double gain = variance_ / (variance_ + r);
  mean_ += gain * innovation;
  variance_ *= (1.0 - gain);
  // The floor follows the accepted samples' model sigma with the follower's time constant.
  const double m = std::isfinite(model_sigma) ? std::min(std::max(model_sigma, 0.0), s) : 0.0;
  model_std_ += kappa * (m - model_std_);
  time_since_update_ = 0.0;
  return FusionOutcome::accepted;
}

}  // namespace tyrefric::estimator
