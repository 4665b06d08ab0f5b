#pragma once
// Online learner of one tyre's zero-slip pneumatic trail t0(Fz) (docs/method.md 4, beyond the
// thesis, after Hsu-Gerdes' learned t_p0). Only samples in the near-linear range are used:
// enough lateral force to form t, small front slip angle, mu_used well below the current
// friction estimate, and an inversion that does not already see partial sliding (the caller
// checks the last one). Each sample's trail is corrected to zero slip with the brush shape
// (t/a = rho(lambda), lambda = cbrt(1 - mu_used/mu_ref), so t0 = t/(3 rho(lambda))), bounded,
// and averaged with exponential forgetting in fixed load bins. A bin is used once it holds
// enough effective samples (and stays in use until forgetting
// has removed most of them); its t0 gives a_eff = 3 t0. Fixed-size state: no allocation.
#include <array>
#include <cstdint>

#include "tyrefric/estimator/config.hpp"

namespace tyrefric::estimator {

class ZeroSlipTrailLearner {
 public:
  static constexpr std::size_t kMaxBins = 32;

  explicit ZeroSlipTrailLearner(const TrailLearnerConfig& config) noexcept;

  // Offers one sample; returns true when it was used. mu_reference is the current estimate of
  // the friction potential (the correction to zero slip needs it).
  bool offer(double dt, double fz, double fy, double trail, double slip_angle, double mu_used,
             double mu_reference) noexcept;

  // Learned t0 [m] at load fz, or a value <= 0 when no usable bin covers fz.
  double zero_slip_trail(double fz) const noexcept;

  bool enabled() const noexcept { return config_.enabled; }
  void reset() noexcept;

 private:
  int bin_of(double fz) const noexcept;
  bool usable(int bin) const noexcept;

  TrailLearnerConfig config_;  // copied at construction; its vector is never resized afterwards
  std::size_t bins_;
  std::array<double, kMaxBins> mean_{}, weight_{}, centre_{};
  std::array<bool, kMaxBins> trained_{};
};

}  // namespace tyrefric::estimator
