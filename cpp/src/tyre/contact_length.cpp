#include "tyrefric/tyre/contact_length.hpp"

#include <cmath>
#include <stdexcept>

#include "tyrefric/detail/interpolation.hpp"

namespace tyrefric::tyre {

const char* to_string(HalfLengthSource source) noexcept {
  return source == HalfLengthSource::footprint ? "footprint" : "effective_trail";
}

ContactLength::ContactLength(HalfLengthSource source, LoadCurve curve, const std::string& key_prefix)
    : source_(source), curve_(std::move(curve)) {
  if (curve_.model == LoadCurve::Model::table) {
    if (curve_.fz.size() < 2 || curve_.fz.size() != curve_.values.size()) {
      throw std::invalid_argument(key_prefix + ": expected fz_n and the value column of equal length >= 2, got " +
                                  std::to_string(curve_.fz.size()) + " and " + std::to_string(curve_.values.size()));
    }
    for (std::size_t i = 0; i < curve_.fz.size(); ++i) {
      if (!(curve_.values[i] > 0.0) || !(curve_.fz[i] > 0.0)) {
        throw std::invalid_argument(key_prefix + ": expected positive loads and lengths, element " + std::to_string(i) +
                                    " is not");
      }
      if (i > 0 && !(curve_.fz[i] > curve_.fz[i - 1])) {
        throw std::invalid_argument(key_prefix + ".fz_n: expected strictly increasing values");
      }
    }
  } else if (!(curve_.power_law_k > 0.0 && std::isfinite(curve_.power_law_n))) {
    throw std::invalid_argument(key_prefix + ".power_law_k: expected a number > 0, got " +
                                std::to_string(curve_.power_law_k));
  }
}

HalfLength ContactLength::half_length(double fz) const noexcept {
  HalfLength out;
  if (curve_.model == LoadCurve::Model::table) {
    const auto r = detail::interpolate(curve_.fz, curve_.values, fz);
    out.value = r.value;
    out.extrapolated = r.clamped;
  } else if (std::isfinite(fz) && fz > 0.0) {
    out.value = curve_.power_law_k * std::pow(fz, curve_.power_law_n);
    if (!std::isfinite(out.value) || out.value <= 0.0) out = {curve_.power_law_k, true};
  } else {
    out = {curve_.power_law_k, true};
  }
  if (source_ == HalfLengthSource::effective_trail) out.value *= 3.0;  // a_eff = 3 t0 (docs/method.md 4)
  return out;
}

}  // namespace tyrefric::tyre
