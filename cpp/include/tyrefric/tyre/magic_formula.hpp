#pragma once
// Pacejka's Magic Formula tyre, pure lateral slip at zero camber: lateral force Fy,
// aligning moment Mz = -t*Fy + Mzr with the pneumatic trail t and the residual torque
// Mzr (Pacejka, Tire and Vehicle Dynamics, 2006/2012, ch. 4.3.2, eqs. 4.E19-4.E49),
// for MF 5.2 (FITTYP 6 / 21, or PROPERTY_FILE_FORMAT 'PAC2002' / 'MF_05') and MF 6.1
// (FITTYP 61 / 62, or 'PAC2006' / 'MF_61' / 'MF_62') property files (.tir).
// It is the truth tyre of simulations and the source of calibrated characteristics;
// it is not combined slip, camber, turn slip, inflation pressure or transient behaviour
// (those coefficients are read when present but have no effect here).
//
// Sign conventions. Property files use the ISO/TYDEX slip angle, for which a positive
// alpha gives a negative Fy (the published 205/60R15 set: PKY1 < 0 with PDY1 < 0). This
// project's slip angle (docs/method.md section 0) has the opposite sign: positive alpha gives
// positive Fy. evaluate() takes METHOD's alpha and evaluates the formula at
// alpha_ISO = -alpha; Fy and Mz are the same physical quantities in both (ISO 8855 axes),
// so they are returned unchanged and Mz = -t*Fy + Mzr holds with t >= 0.
//
// Construction parses and validates (std::invalid_argument naming the key); evaluate() is
// noexcept, allocation-free and reports bad input through `valid`, never NaN.

#include <string>

namespace tyrefric::tyre {

enum class MagicFormulaVersion { mf52, mf61 };

// The vehicle side a property file was measured on (TYRESIDE; 'LEFT' when absent).
enum class TyreSide { left, right };

// The coefficients the pure-lateral, zero-camber equations use. Names follow the
// property file; units: FNOMIN [N], UNLOADED_RADIUS [m], everything else [-] (QDZ1 and
// QDZ6 scale with R0 in the equations).
struct MagicFormulaCoefficients {
  MagicFormulaVersion version = MagicFormulaVersion::mf61;
  TyreSide measured_side = TyreSide::left;  // TYRESIDE
  double fnomin = 0.0;           // nominal load Fz0 [N]
  double unloaded_radius = 0.0;  // R0 [m]
  // Lateral force, pure side slip.
  double pcy1 = 0, pdy1 = 0, pdy2 = 0, pey1 = 0, pey2 = 0, pey3 = 0;
  double pky1 = 0, pky2 = 0, pky4 = 2.0;  // PKY4 exists in MF 6.1 only (MF 5.2 has the constant 2)
  double phy1 = 0, phy2 = 0, pvy1 = 0, pvy2 = 0;
  double pty1 = 0, pty2 = 0;  // MF 5.2 relaxation length (0 when absent; not used by evaluate())
  // Aligning moment, pure side slip.
  double qbz1 = 0, qbz2 = 0, qbz3 = 0, qbz9 = 0, qbz10 = 0, qcz1 = 0;
  double qdz1 = 0, qdz2 = 0, qdz6 = 0, qdz7 = 0;
  double qez1 = 0, qez2 = 0, qez3 = 0, qez4 = 0;
  double qhz1 = 0, qhz2 = 0;
  // Scaling factors (1 = as fitted).
  double lfzo = 1, lcy = 1, lmuy = 1, ley = 1, lky = 1, lhy = 1, lvy = 1, ltr = 1, lres = 1, lsgal = 1;
};

struct MagicFormulaLateral {
  double fy = 0.0;              // lateral force [N], docs/method.md 0 sign (alpha > 0 -> Fy > 0)
  double mz = 0.0;              // aligning moment [N m], = -pneumatic_trail*fy + residual_torque
  double pneumatic_trail = 0.0; // t of the trail part [m]
  double residual_torque = 0.0; // Mzr [N m]
  double apparent_trail = 0.0;  // -Mz/Fy [m] (0 where |Fy| < 1e-9 N)
  double mu = 0.0;              // truth friction |PDY1 + PDY2 dfz| * LMUY * scaling [-]
  bool valid = false;           // false: non-finite input, Fz <= 0, |alpha| >= pi/2 or scaling <= 0
};

class MagicFormulaTyre {
 public:
  // Validates: FNOMIN > 0, UNLOADED_RADIUS > 0, PCY1 > 0, PKY2 != 0, QCZ1 > 0, PDY1 != 0,
  // LFZO, LMUY, LCY > 0, all finite.
  explicit MagicFormulaTyre(const MagicFormulaCoefficients& coefficients);

  // Parses a property file's text; `source` names it in error messages.
  static MagicFormulaTyre from_tir_text(const std::string& text, const std::string& source);
  static MagicFormulaTyre from_tir_file(const std::string& path);

  // slip_angle [rad] (METHOD sign), fz [N], friction_scaling [-] multiplies LMUY.
  MagicFormulaLateral evaluate(double slip_angle, double fz, double friction_scaling = 1.0) const noexcept;

  // Truth friction coefficient |PDY1 + PDY2 dfz| * LMUY * friction_scaling at load fz.
  double friction_coefficient(double fz, double friction_scaling = 1.0) const noexcept;

  // The same tyre mounted on `side`: itself on its measured side (TYRESIDE), else its mirror
  // image (asymmetric coefficients negated, as MF tools do), so that Fy_mirrored(alpha) =
  // -Fy(-alpha) and Mz_mirrored(alpha) = -Mz(-alpha).
  MagicFormulaTyre mounted_on(TyreSide side) const;

  const MagicFormulaCoefficients& coefficients() const noexcept { return c_; }

 private:
  MagicFormulaCoefficients c_;
};

}  // namespace tyrefric::tyre
