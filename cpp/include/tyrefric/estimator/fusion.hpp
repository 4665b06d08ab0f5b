#pragma once
// Fusion of one wheel's per-sample friction potential over time (docs/method.md 6, beyond the
// thesis): a scalar Kalman filter with a random-walk state, mu_k = mu_{k-1} + w, var(w) = q^2 dt,
// updated with each valid sample weighted by 1/sigma^2, with outlier gating. Two additions make
// "follows a change of surface within follow_time_s" a property rather than a hope:
//  - a gain floor: the variance is kept at or above the level whose gain is that of a
//    first-order follower with time constant follow_time_s/3 (95 % of a step in follow_time_s);
//  - reacquisition: if every sample has been gated out for follow_time_s/2, the estimate
//    restarts at the mean of the gated samples (a jump larger than the gate);
//  - a change detector: a two-sided CUSUM of the normalised innovations (capped at the gate, so
//    one spike cannot fire it) re-opens the estimate when the samples drift persistently
//    away from it in one direction, even by less than the gate (docs/method.md 6);
//  - a model-error floor: averaging removes noise, not a wrong characteristic, so the reported
//    sigma is sqrt(variance + m^2) with m the recent samples' model-error sigma.
// Through unobservable stretches it holds its value while its variance grows.
#include "tyrefric/estimator/config.hpp"

namespace tyrefric::estimator {

// reopened: the change detector fired; the estimate restarted from the prior's variance and took
// this sample (so it is also an update).
enum class FusionOutcome : unsigned char { predicted_only, accepted, rejected, reacquired, reopened };

class FrictionFusion {
 public:
  explicit FrictionFusion(const FusionConfig& config) noexcept;

  // Advances time by dt [s] (>= 0); with a measurement (mu, sigma > 0) also updates. `model_sigma`
  // (<= sigma) is the part of sigma that is correlated from sample to sample (model error): it
  // does not average out, so std() never falls below its recent level (docs/method.md 6).
  FusionOutcome step(double dt, bool has_measurement, double mu, double sigma, double model_sigma = 0.0) noexcept;

  // mu can never be below what the tyre is using: lifts the estimate to a lower bound (a sample's
  // mu_used - k sigma) when it has fallen under it, e.g. after a change from low to high mu
  // while the trail is not informative (docs/method.md 6, "Bounds").
  void raise_to(double lower_bound) noexcept;

  // A second change detector, on how far a sample's measured trail lies from the trail the
  // estimate predicts for it (normalised, WheelInversion::trail_residual). What it sums is the
  // change of that residual, its value less its running mean (time constant follow_time_s): a
  // model bias shifts the residual steadily, a change of surface abruptly. The same two-sided
  // CUSUM, capped at the gate, re-opens the estimate (reopened); a single residual, or that CUSUM,
  // beyond trail_contradiction_sigma returns rejected (the sample contradicts the estimate);
  // otherwise accepted. Before the first update there is nothing to contradict: predicted_only.
  // It never moves the mean. `residual` is the same residual in metres (t - T): its running mean
  // (same time constant, restarted with the rest of the check) is where the samples lie, whatever
  // the fusion took (docs/method.md 6, "The estimate's upper end").
  FusionOutcome check_trail(double dt, double normalised, double residual = 0.0) noexcept;
  // That running mean [m]; has_trail_offset() is false until a residual has been summed since the
  // estimate (re)started.
  double trail_offset() const noexcept { return trail_offset_; }
  bool has_trail_offset() const noexcept { return trail_primed_; }

  // A trail contradicted the estimate (check_trail returned rejected) and no later sample has set
  // a level since (an update by step, or a re-opening): what it contradicted is the held value,
  // so that stays in doubt (docs/method.md 6, "Trail residual").
  bool contradicted() const noexcept { return contradicted_; }

  double mean() const noexcept { return mean_; }
  double std() const noexcept;
  double time_since_update() const noexcept { return time_since_update_; }
  // Samples taken since the estimate (re)started (reset, re-opening; a reacquisition counts the
  // gated samples it restarted from).
  int updates() const noexcept { return updates_; }
  void reset() noexcept;

 private:
  FusionConfig config_;
  double mean_, variance_, time_since_update_ = 0.0;
  double model_std_ = 0.0;  // floor: the recent accepted samples' model-error sigma
  bool model_primed_ = false;  // the floor starts at the first sample's model sigma, not at 0
  double gated_time_ = 0.0, gated_sum_ = 0.0, gated_weight_ = 0.0;
  double cusum_up_ = 0.0, cusum_down_ = 0.0;  // change detector statistics [sigma]
  double trail_up_ = 0.0, trail_down_ = 0.0;  // ... on the trail residuals [sigma]
  double trail_mean_ = 0.0;                     // their running mean [sigma]
  double trail_offset_ = 0.0;                   // ... and of the residuals in metres [m]
  bool trail_primed_ = false;
  bool contradicted_ = false, contradicted_now_ = false;  // ... and on the sample being fused
  void reopen() noexcept;               // back to the prior's uncertainty, every detector restarted
  FusionOutcome update(double dt, bool has_measurement, double mu, double sigma, double model_sigma) noexcept;
  void restart_trail_check() noexcept;
  int updates_ = 0, gated_count_ = 0;
};

}  // namespace tyrefric::estimator
