#pragma once
// A wheel's tyre aligning moment departing at once from where its last few samples lay
// (docs/method.md 6, "A surface step"). The contact crossing onto another surface changes Mz
// within a sample or two while the car's motion, and so the estimator's Fy, follows only over
// the next samples: the held estimate belongs to the surface behind, and on that sample it is
// not valid. Steering and noise move Mz far less from one sample to the next (a few N m).
// Fixed storage: the real-time path allocates nothing.
#include <array>

namespace tyrefric::estimator {

class MomentJumpDetector {
 public:
  static constexpr int kWindow = 5;  // samples whose mean Mz is the reference (25 ms at 200 Hz)

  // sigmas: how far, in the sample's Mz noise, a moment may depart from the window's mean
  // (0: never a jump); moment_std: the per-sample sigma of Mz noise (estimator.input_std) [N m].
  MomentJumpDetector(double sigmas, double moment_std) noexcept;

  // This sample's tyre moment [N m]: true if it lies more than sigmas * moment_std *
  // sqrt(1 + 1/kWindow) (the sigma of a sample less the mean of kWindow others) from the mean of
  // the last kWindow moments. A non-finite moment is no sample: false, and the window restarts.
  bool update(double mz) noexcept;
  void reset() noexcept;

 private:
  double threshold_;  // [N m]; 0: off
  std::array<double, kWindow> recent_{};
  int count_ = 0, next_ = 0;
};

}  // namespace tyrefric::estimator
