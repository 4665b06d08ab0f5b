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
  time_since_update_ = 0.0;
  reopen();
}

void FrictionFusion::restart_trail_check() noexcept {
  trail_up_ = trail_down_ = trail_mean_ = trail_offset_ = 0.0;
  trail_primed_ = false;
}

void FrictionFusion::reopen() noexcept {
  // Start again from the prior's uncertainty, so the next samples set the level (and sigma says
  // "unknown" until then).
  variance_ = std::max(variance_, config_.initial_std * config_.initial_std);
  model_std_ = 0.0;
  model_primed_ = false;
  updates_ = 0;
  cusum_up_ = cusum_down_ = 0.0;
  restart_trail_check();
  gated_time_ = gated_sum_ = gated_weight_ = 0.0;
  gated_count_ = 0;
  contradicted_ = contradicted_now_ = false;
}

FusionOutcome FrictionFusion::check_trail(double dt, double normalised, double residual) noexcept {
  if (updates_ == 0 || !std::isfinite(normalised)) return FusionOutcome::predicted_only;
  if (!(dt >= 0.0) || !std::isfinite(dt)) dt = 0.0;
  const double gate = config_.outlier_gate_sigma;
  const double change = trail_primed_ ? normalised - trail_mean_ : 0.0;
  const double kappa = -std::expm1(-dt / config_.follow_time_s);
  const bool primed = trail_primed_;
  trail_mean_ = primed ? trail_mean_ + kappa * (std::clamp(normalised, -gate, gate) - trail_mean_)
                       : std::clamp(normalised, -gate, gate);
  trail_offset_ = primed ? trail_offset_ + kappa * (residual - trail_offset_) : residual;
  trail_primed_ = true;
  if (config_.change_threshold_sigma > 0.0) {
    const double z = std::clamp(change, -gate, gate);
    trail_up_ = std::max(0.0, trail_up_ + z - config_.change_drift_sigma);
    trail_down_ = std::max(0.0, trail_down_ - z - config_.change_drift_sigma);
    if (trail_up_ > config_.change_threshold_sigma || trail_down_ > config_.change_threshold_sigma) {
      reopen();
      return FusionOutcome::reopened;
    }
  }
  // Contradicted: this residual alone, or the drift summed so far (a change under way that has
  // not yet re-opened the estimate).
  const double k = config_.trail_contradiction_sigma;
  const bool contradicted = k > 0.0 && (std::fabs(normalised) > k || std::max(trail_up_, trail_down_) > k);
  if (contradicted) contradicted_ = contradicted_now_ = true;
  return contradicted ? FusionOutcome::rejected : FusionOutcome::accepted;
}

double FrictionFusion::std() const noexcept { return std::sqrt(variance_ + model_std_ * model_std_); }

void FrictionFusion::raise_to(double lower_bound) noexcept {
  if (std::isfinite(lower_bound) && lower_bound > mean_) mean_ = lower_bound;
}

FusionOutcome FrictionFusion::step(double dt, bool has_measurement, double mu, double sigma,
                                   double model_sigma) noexcept {
  const bool contradicted_now = contradicted_now_;
  contradicted_now_ = false;
  const FusionOutcome outcome = update(dt, has_measurement, mu, sigma, model_sigma);
  // A level set by this sample clears an earlier contradiction, not one made by this sample.
  if (!contradicted_now && (outcome == FusionOutcome::accepted || outcome == FusionOutcome::reacquired ||
                            outcome == FusionOutcome::reopened)) {
    contradicted_ = false;
  }
  return outcome;
}

FusionOutcome FrictionFusion::update(double dt, bool has_measurement, double mu, double sigma,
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
  bool reopened = false;
  if (config_.change_threshold_sigma > 0.0) {
    const double z = std::clamp(innovation / std::sqrt(variance_ + r), -gate, gate);
    cusum_up_ = std::max(0.0, cusum_up_ + z - config_.change_drift_sigma);
    cusum_down_ = std::max(0.0, cusum_down_ - z - config_.change_drift_sigma);
    if (cusum_up_ > config_.change_threshold_sigma || cusum_down_ > config_.change_threshold_sigma) {
      // The samples no longer scatter about the estimate: this and the next samples set the level.
      reopen();
      reopened = true;
    }
  }
  if (innovation * innovation > gate * gate * (variance_ + r)) {
    gated_time_ += dt;
    gated_sum_ += mu / r;
    gated_weight_ += 1.0 / r;
    ++gated_count_;
    if (gated_time_ < 0.5 * config_.follow_time_s) return FusionOutcome::rejected;
    mean_ = gated_sum_ / gated_weight_;  // a persistent jump beyond the gate: restart there
    variance_ = r;
    model_std_ = std::isfinite(model_sigma) ? std::min(std::max(model_sigma, 0.0), s) : 0.0;
    model_primed_ = true;
    updates_ = gated_count_;  // the restart is the mean of these
    restart_trail_check();
    gated_time_ = gated_sum_ = gated_weight_ = 0.0;
    gated_count_ = 0;
    time_since_update_ = 0.0;
    return FusionOutcome::reacquired;
  }
  gated_time_ = gated_sum_ = gated_weight_ = 0.0;
  gated_count_ = 0;
  const double gain = variance_ / (variance_ + r);
  mean_ += gain * innovation;
  variance_ *= (1.0 - gain);
  // The floor follows the accepted samples' model sigma with the follower's time constant.
  const double m = std::isfinite(model_sigma) ? std::min(std::max(model_sigma, 0.0), s) : 0.0;
  model_std_ = model_primed_ ? model_std_ + kappa * (m - model_std_) : m;
  model_primed_ = true;
  updates_ = std::min(updates_ + 1, 1 << 30);
  time_since_update_ = 0.0;
  return reopened ? FusionOutcome::reopened : FusionOutcome::accepted;
}

}  // namespace tyrefric::estimator
