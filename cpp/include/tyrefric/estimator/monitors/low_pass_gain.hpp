#pragma once
// The gain 1 - exp(-dt / tau) of a first-order low-pass, remembered for the last dt: in a
// fixed-rate loop every sample has the same dt, so exp runs once instead of once a sample.
// The value is exactly the one the formula gives for that dt. noexcept, allocation-free.
#include <cmath>
#include <limits>

namespace tyrefric::estimator::monitors {

class LowPassGain {
 public:
  explicit LowPassGain(double tau) noexcept : tau_(tau) {}
  double operator()(double dt) noexcept {
    if (!(dt == dt_)) {  // also when either is NaN: then always recomputed
      dt_ = dt;
      gain_ = 1.0 - std::exp(-dt / tau_);
    }
    return gain_;
  }

 private:
  double tau_;
  double dt_ = std::numeric_limits<double>::quiet_NaN();
  double gain_ = 0.0;
};

}  // namespace tyrefric::estimator::monitors
