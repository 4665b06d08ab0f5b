#pragma once
// Half contact length a(Fz) used by the brush inversion (docs/method.md 4). Two explicit sources:
//  - footprint: the measured static footprint (thesis appendix A2) - the thesis' choice;
//  - effective_trail: a_eff = 3 t0(Fz) from the tyre's zero-slip pneumatic trail (bench data
//    or a property file), consistent for real tyres whose t0 exceeds a_footprint/3.
// Each is a piecewise-linear table (clamped outside, marked) or a power law k Fz^n.
#include <string>
#include <vector>

namespace tyrefric::tyre {

enum class HalfLengthSource { footprint, effective_trail };
const char* to_string(HalfLengthSource source) noexcept;

// A positive function of wheel load: a table (fz [N] strictly increasing, values > 0) or a
// power law value = k * Fz^n (k > 0, Fz in N).
struct LoadCurve {
  enum class Model { table, power_law };
  Model model = Model::table;
  std::vector<double> fz;      // [N]
  std::vector<double> values;  // [m]
  double power_law_k = 0.0;
  double power_law_n = 0.0;
};

struct HalfLength {
  double value = 0.0;         // a [m]
  bool extrapolated = false;  // Fz outside the table (clamped) or Fz <= 0 / non-finite
};

class ContactLength {
 public:
  // `curve` is the footprint half length (footprint) or the zero-slip trail t0 (effective_trail).
  // Throws std::invalid_argument naming `key_prefix` for an invalid curve.
  ContactLength(HalfLengthSource source, LoadCurve curve, const std::string& key_prefix = "tyre");

  HalfLength half_length(double fz) const noexcept;

  HalfLengthSource source() const noexcept { return source_; }
  const LoadCurve& curve() const noexcept { return curve_; }

 private:
  HalfLengthSource source_;
  LoadCurve curve_;
};

}  // namespace tyrefric::tyre
