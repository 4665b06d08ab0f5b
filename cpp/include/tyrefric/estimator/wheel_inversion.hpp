#pragma once
// The one place where the estimator inverts a tyre characteristic for one wheel (docs/method.md 6):
// from Fy, Mz, Fz and the half contact length to lambda, the two friction-potential routes,
// mu_used and the per-sample sigma, with the validity flags of that step. The characteristic
// is [tyre.characteristic]: the closed-form brush (thesis, default; tyre/brush) or a calibrated
// table T(u; Fz[, mu]) (tyre/characteristic, docs/characteristic.md). For the table,
// adhesion_fraction is the brush-equivalent lambda = (1 - u)^(1/3) and both routes report
// |Fy|/(u Fz). The per-sample sigma carries the sensor noise (estimator.input_std) and the model
// errors (estimator.model_error: the axle split's relative Fy error, the characteristic's relative
// trail error), so that it covers what averaging cannot remove (docs/method.md 6).
#include <cstdint>

#include "tyrefric/estimator/config.hpp"
#include "tyrefric/tyre/characteristic.hpp"

namespace tyrefric::estimator {

struct WheelInversionResult {
  double adhesion_fraction = 0.0;  // lambda [-]
  double trail = 0.0;              // t = -Mz/Fy [m]
  double transition_point = 0.0;   // x_t [m]
  double mu_potential_mz = 0.0;    // Mz route (thesis "01"); 0 where invalid
  double mu_potential_fy = 0.0;    // Fy route (thesis "02"); 0 where not observable
  double mu_potential = 0.0;       // the value handed to the fusion
  double mu_potential_std = 0.0;   // its first-order sigma (sensor noise and model error)
  double mu_potential_model_std = 0.0;  // the model-error part alone: correlated, it does not average out
  double mu_used = 0.0;            // |Fy|/Fz
  double mu_used_std = 0.0;        // its sigma, with the lateral-force model error [-]
  double fy_std = 0.0, mz_std = 0.0;  // this sample's sigma of Fy [N] and Mz [N m]: noise and model error
  double fy_model_std = 0.0, mz_model_std = 0.0;  // ... their model-error parts
  std::uint32_t flags = 0;         // Flag bits of this step
  bool observable = false;         // mu_potential carries information
  bool upper_bounded = false;      // ... and a value, not only a lower bound: its upper end is finite
};

// A sample read against a friction coefficient (the fused estimate mu +- mu_std): its measured
// apparent trail t = -Mz/Fy less the trail the characteristic predicts for its Fy and Fz at mu,
// over that difference's sigma (the sensor noise and model errors of this sample and the
// estimate's sigma carried through dT/dmu). Well conditioned where the per-sample inversion is
// not: a trail near full adhesion says little about mu, but a lot against a low estimate
// (docs/method.md 6, "Trail residual").
struct TrailResidual {
  double normalised = 0.0;  // (t - T(|Fy|/(mu Fz); Fz, mu)) / its sigma [-]
  double predicted = 0.0;   // T [m]
  double residual = 0.0;    // t - T [m]
  bool valid = false;       // false: no prediction at this mu (out of the model's reach)
  // The residual as a measurement of mu, linearised at mu (docs/method.md 6, "Lower bounds as
  // measurements"): r + sensitivity (mu' - mu) = 0 at the mu' the sample says.
  double sensitivity = 0.0;  // dr/dmu along u = |Fy|/(mu Fz), negative on a branch [m]
  double sample_std = 0.0;   // sigma of r from this sample's inputs alone, without the estimate's [m]
  double model_std = 0.0;    // ... its model-error part, correlated from sample to sample [m]
};

// The fused estimate read where its samples lie (docs/method.md 6, "The estimate's upper end").
struct EstimateUpperEnd {
  bool bounded = true;  // false: the mean trail k model sigmas longer is no sliding at all
  double std = 0.0;     // the distance from the mean trail's mu to that trail's, over k [-]
};

class WheelInversion {
 public:
  explicit WheelInversion(const EstimatorConfig& config);
  WheelInversionResult invert(double fy, double mz, double fz, double half_length) const noexcept;
  // `sample` is invert()'s result for the same fy, mz, fz: its sigmas are reused, not recomputed.
  TrailResidual trail_residual(double fy, double mz, double fz, double half_length, double mu, double mu_std,
                               const WheelInversionResult& sample) const noexcept;
  // The samples' mean trail (m) at this Fy and Fz, inverted as it is and k model-error sigmas of
  // Mz longer (k = model_upper_bound_sigmas). Averaging removes the samples' noise, not a model
  // error that all of them share (the characteristic's trail, the piezo reset state), so the
  // estimate they make is a value only while that longer trail still gives a finite mu. Nothing
  // to read (bad input, a trail of the wrong sign): bounded, std 0.
  EstimateUpperEnd estimate_upper_end(double fy, double fz, double half_length, double trail) const noexcept;
  // The characteristic the wheel is inverted with (its force curve, if any, also shapes the split).
  const tyre::TyreCharacteristic& characteristic() const noexcept { return characteristic_; }

 private:
  struct MomentSigmas {  // one rule for both readings of a sample
    double fy, mz, model_fy, model_mz;  // total and model-error sigma of Fy [N] and Mz [N m]
  };
  MomentSigmas sigmas(double fy, double mz) const noexcept;

  double adhesion_min_, adhesion_max_, min_lateral_force_, min_mu_used_;
  double upper_sigmas_;  // how much longer a trail the upper end of a sample's mu allows [sigma_Mz]
  double model_upper_sigmas_;  // ... and of the estimate's [model-error sigma_Mz]
  InputStd sigma_;
  ModelErrorConfig model_error_;
  double absolute_mz_;  // [N m] the absolute part of the Mz model error (unmodelled moments, reset state)
  tyre::TyreCharacteristic characteristic_;  // built (and its table validated) at construction
};

}  // namespace tyrefric::estimator
