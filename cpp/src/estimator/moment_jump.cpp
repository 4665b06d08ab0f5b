#include "tyrefric/estimator/moment_jump.hpp"

#include <cmath>

namespace tyrefric::estimator {

MomentJumpDetector::MomentJumpDetector(double sigmas, double moment_std) noexcept
    : threshold_(sigmas > 0.0 && moment_std > 0.0 ? sigmas * moment_std * std::sqrt(1.0 + 1.0 / kWindow) : 0.0) {}

void MomentJumpDetector::reset() noexcept { count_ = next_ = 0; }

bool MomentJumpDetector::update(double mz) noexcept {
  if (!std::isfinite(mz)) {
    reset();
    return false;
  }
  bool jumped = false;
  if (threshold_ > 0.0 && count_ == kWindow) {
    double mean = 0.0;
    for (const double m : recent_) mean += m;
    mean /= kWindow;
    jumped = std::fabs(mz - mean) > threshold_;
  }
  recent_[static_cast<std::size_t>(next_)] = mz;
  next_ = (next_ + 1) % kWindow;
  if (count_ < kWindow) ++count_;
  return jumped;
}

}  // namespace tyrefric::estimator
