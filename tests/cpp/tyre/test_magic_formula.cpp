// Magic Formula evaluator (Pacejka 2006 ch. 4.3.2, pure lateral, zero camber) against hand
// calculations written out below, basic properties, and the .tir parser's error messages.
#include "tyrefric/tyre/magic_formula.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace tyrefric::tyre;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }

std::string bundled_tir() { return std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/pacejka2006_205_60R15.tir"; }

// A property file with the published set's main coefficients and no shifts/asymmetry.
MagicFormulaCoefficients symmetric_coefficients() {
  MagicFormulaCoefficients c;
  c.version = MagicFormulaVersion::mf61;
  c.fnomin = 4000.0;
  c.unloaded_radius = 0.313;
  c.pcy1 = 1.193, c.pdy1 = -0.990, c.pdy2 = 0.145, c.pey1 = -1.003, c.pey2 = -0.537;
  c.pky1 = -14.95, c.pky2 = 2.130, c.pky4 = 2.0;
  c.qbz1 = 8.964, c.qbz2 = -1.106, c.qbz3 = -0.842, c.qbz9 = 18.47, c.qcz1 = 1.180;
  c.qdz1 = 0.100, c.qdz2 = -0.001, c.qez1 = -1.609, c.qez2 = -0.359;
  return c;
}

std::string expect_throw_message(const std::string& text) {
  try {
    MagicFormulaTyre::from_tir_text(text, "test.tir");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "";
}

}  // namespace

TEST(MagicFormula, HandCalculationAtNominalLoad) {
  const auto tyre = MagicFormulaTyre::from_tir_file(bundled_tir());
  // METHOD alpha = -2 deg is ISO alpha = +2 deg; Fz = FNOMIN so dfz = 0.
  const double x = std::tan(deg(2.0));                                  // alpha* = 0.0349208
  const double shy = 0.003, svy = 4000.0 * 0.045;                        // PHY1; Fz*PVY1*lambda'_mu (=1)
  const double kya = -14.95 * 4000.0 * std::sin(2.0 * std::atan(1.0 / 2.130));  // = -46009.1 N/rad
  const double cy = 1.193, dy = -0.990 * 4000.0;                          // Dy = -3960 N
  const double ay = x + shy;
  const double ey = -1.003 * (1.0 - (-0.083) * 1.0);                      // sgn(alpha_y) = +1: -1.086249
  const double by = kya / (cy * dy);                                      // 9.73887
  const double fy = dy * std::sin(cy * std::atan(by * ay - ey * (by * ay - std::atan(by * ay)))) + svy;
  const double at = x + 0.007, ar = x + shy + svy / kya;                  // SHt = QHZ1, SHf = SHy + SVy/Kya
  const double bt = 8.964, ct = 1.180, dt = 4000.0 * (0.313 / 4000.0) * 0.100;  // Dt = 0.0313 m
  const double et = -1.609 * (1.0 + 0.174 * (2.0 / kPi) * std::atan(bt * ct * at));
  const double t = dt * std::cos(ct * std::atan(bt * at - et * (bt * at - std::atan(bt * at)))) * std::cos(deg(2.0));
  const double mzr = 4000.0 * 0.313 * (-0.008) * std::cos(std::atan(18.47 * ar)) * std::cos(deg(2.0));
  const double mz = -t * fy + mzr;
  // The same numbers evaluated once by hand: Fy = -1505.52 N, t = 28.135 mm, Mzr = -8.4764, Mz = 33.882 N m.
  EXPECT_NEAR(fy, -1505.52, 0.01);
  EXPECT_NEAR(mz, 33.882, 0.001);
  const auto r = tyre.evaluate(deg(-2.0), 4000.0, 1.0);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.fy, fy, 1e-9 * std::fabs(fy));
  EXPECT_NEAR(r.pneumatic_trail, t, 1e-12);
  EXPECT_NEAR(r.residual_torque, mzr, 1e-10);
  EXPECT_NEAR(r.mz, mz, 1e-9);
  EXPECT_NEAR(r.apparent_trail, -mz / fy, 1e-12);
  EXPECT_NEAR(r.mu, 0.990, 1e-15);
}

TEST(MagicFormula, HandCalculationOffNominalLoadAndFrictionScaling) {
  const auto tyre = MagicFormulaTyre::from_tir_file(bundled_tir());
  // Fz = 6000 N: dfz = 0.5; scaling 0.5: lambda*_mu = 0.5, lambda'_mu = 10*0.5/(1+9*0.5) = 0.909091 (MF 6.1).
  const double fz = 6000.0, dfz = 0.5, ls = 0.5, lp = 10.0 * 0.5 / (1.0 + 9.0 * 0.5);
  const double x = std::tan(deg(-4.0));  // METHOD +4 deg -> ISO -4 deg
  const double shy = 0.003 + (-0.001) * dfz;
  const double svy = fz * (0.045 + (-0.024) * dfz) * lp;
  const double kya = -14.95 * 4000.0 * std::sin(2.0 * std::atan(fz / (2.130 * 4000.0)));
  const double mu_y = (-0.990 + 0.145 * dfz) * ls;  // -0.45875 -> truth mu 0.45875
  const double dy = mu_y * fz, cy = 1.193;
  const double ay = x + shy;
  const double ey = (-1.003 + (-0.537) * dfz) * (1.0 - (-0.083) * (-1.0));  // sgn(alpha_y) = -1
  const double by = kya / (cy * dy);
  const double fy = dy * std::sin(cy * std::atan(by * ay - ey * (by * ay - std::atan(by * ay)))) + svy;
  const double at = x + 0.007 + (-0.002) * dfz, ar = x + shy + svy / kya;
  const double bt = (8.964 + (-1.106) * dfz + (-0.842) * dfz * dfz) / ls, ct = 1.180;
  const double dt = fz * (0.313 / 4000.0) * (0.100 + (-0.001) * dfz);
  const double et = (-1.609 + (-0.359) * dfz) * (1.0 + 0.174 * (2.0 / kPi) * std::atan(bt * ct * at));
  const double t = dt * std::cos(ct * std::atan(bt * at - et * (bt * at - std::atan(bt * at)))) * std::cos(deg(4.0));
  const double mzr = fz * 0.313 * (-0.008) * ls * std::cos(std::atan(18.47 / ls * ar)) * std::cos(deg(4.0));
  const auto r = tyre.evaluate(deg(4.0), fz, ls);
  ASSERT_TRUE(r.valid);
  EXPECT_GT(r.fy, 0.0);  // METHOD sign: positive alpha, positive Fy
  EXPECT_NEAR(r.fy, fy, 1e-9 * std::fabs(fy));
  EXPECT_NEAR(r.mz, -t * fy + mzr, 1e-9);
  EXPECT_NEAR(r.mu, 0.45875, 1e-12);
  EXPECT_NEAR(tyre.friction_coefficient(fz, ls), 0.45875, 1e-12);
}

TEST(MagicFormula, Mf52ScalesTheVerticalShiftLinearly) {
  const auto mf61 = MagicFormulaTyre::from_tir_file(bundled_tir());
  MagicFormulaCoefficients c = mf61.coefficients();
  c.version = MagicFormulaVersion::mf52;
  const MagicFormulaTyre mf52(c);
  // At alpha_ISO = -SHy the sine term vanishes and Fy = SVy: MF 6.1 uses lambda'_mu
  // (0.3 -> 3/3.7), MF 5.2 uses LMUY itself (0.3). Fz = FNOMIN: SVy = 4000*0.045*lambda.
  const double a = std::atan(0.003);  // METHOD alpha whose ISO alpha* = tan(-a) = -0.003 = -PHY1
  EXPECT_NEAR(mf61.evaluate(a, 4000.0, 0.3).fy, 4000.0 * 0.045 * 3.0 / 3.7, 1e-9);
  EXPECT_NEAR(mf52.evaluate(a, 4000.0, 0.3).fy, 4000.0 * 0.045 * 0.3, 1e-9);
}

TEST(MagicFormula, OddSymmetryWithoutShifts) {
  const MagicFormulaTyre tyre(symmetric_coefficients());
  for (double fz : {2000.0, 4000.0, 6000.0}) {
    for (double a_deg : {0.5, 2.0, 5.0, 12.0}) {
      const auto p = tyre.evaluate(deg(a_deg), fz), n = tyre.evaluate(deg(-a_deg), fz);
      EXPECT_NEAR(p.fy, -n.fy, 1e-9 * std::fabs(p.fy));
      EXPECT_NEAR(p.mz, -n.mz, 1e-9 * std::fabs(p.mz) + 1e-12);
      EXPECT_GT(p.fy, 0.0);
      EXPECT_LT(p.mz, 0.0);  // Mz = -t Fy with t > 0 (docs/method.md 0)
    }
    const auto z = tyre.evaluate(0.0, fz);
    EXPECT_EQ(z.fy, 0.0);
  }
}

TEST(MagicFormula, PeakEqualsDAndSlopeEqualsKya) {
  const MagicFormulaTyre tyre(symmetric_coefficients());
  for (double fz : {2000.0, 4000.0, 6000.0}) {
    double peak = 0.0;
    for (double a = 0.0; a < deg(30.0); a += deg(0.005)) peak = std::max(peak, tyre.evaluate(a, fz).fy);
    const double dfz = (fz - 4000.0) / 4000.0;
    const double d = std::fabs(-0.990 + 0.145 * dfz) * fz;  // |Dy|: the peak of D sin(C atan(...)) for E <= 1
    EXPECT_NEAR(peak, d, 1e-5 * d) << fz;
    // dFy/dalpha at 0 = |Kya| = 14.95*4000*sin(2 atan(Fz/(2.13*4000))); at Fz0: 46009.1 N/rad.
    const double kya = 14.95 * 4000.0 * std::sin(2.0 * std::atan(fz / (2.130 * 4000.0)));
    const double h = 1e-6;
    const double slope = (tyre.evaluate(h, fz).fy - tyre.evaluate(-h, fz).fy) / (2.0 * h);
    EXPECT_NEAR(slope, kya, 1e-6 * kya) << fz;
    // Zero-slip trail = Dt = Fz (R0/Fz0) (QDZ1 + QDZ2 dfz) (no shifts: cos(0) = 1).
    const double dt = fz * (0.313 / 4000.0) * (0.100 - 0.001 * dfz);
    EXPECT_NEAR(tyre.evaluate(h, fz).pneumatic_trail, dt, 1e-9);
  }
  EXPECT_NEAR(14.95 * 4000.0 * std::sin(2.0 * std::atan(1.0 / 2.130)), 46009.1, 0.1);
}

TEST(MagicFormula, InvalidInputsAreFlaggedNotNaN) {
  const MagicFormulaTyre tyre(symmetric_coefficients());
  for (const auto& r : {tyre.evaluate(NAN, 4000.0), tyre.evaluate(0.1, 0.0), tyre.evaluate(0.1, -5.0),
                        tyre.evaluate(0.1, 4000.0, 0.0), tyre.evaluate(kPi / 2, 4000.0),
                        tyre.evaluate(0.1, INFINITY)}) {
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.fy, 0.0);
    EXPECT_EQ(r.mz, 0.0);
  }
}

TEST(MagicFormula, ParserRejectsBadFilesNamingTheKey) {
  const std::string base =
      "[MODEL]\nFITTYP = 61\n[DIMENSION]\nUNLOADED_RADIUS = 0.313 $ R0\n[VERTICAL]\nFNOMIN = 4000\n"
      "[LATERAL_COEFFICIENTS]\nPCY1 = 1.193\nPDY1 = -0.99\nPKY1 = -14.95\nPKY2 = 2.13\nPKY4 = 2\n"
      "[ALIGNING_COEFFICIENTS]\nQBZ1 = 8.964\nQCZ1 = 1.18\nQDZ1 = 0.1\n";
  EXPECT_NO_THROW(MagicFormulaTyre::from_tir_text(base, "test.tir"));
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_EQ(expect_throw_message(replace("FITTYP = 61", "FITTYP = 52")),
            "test.tir:2: FITTYP = 52: not supported; expected 6 or 21 (MF 5.2), 61 (MF 6.1) or 62 (MF 6.2)");
  EXPECT_EQ(expect_throw_message(replace("QCZ1 = 1.18\n", "")), "test.tir: QCZ1 is missing");
  EXPECT_EQ(expect_throw_message(replace("PKY4 = 2\n", "")), "test.tir: PKY4 is missing");
  EXPECT_EQ(expect_throw_message(replace("PDY1 = -0.99", "PDY1 = abc")),
            "test.tir:9: PDY1 = 'abc': expected a finite number");
  EXPECT_EQ(expect_throw_message(replace("FNOMIN = 4000", "FNOMIN = -4000")),
            "test.tir: Magic Formula coefficient FNOMIN = -4000: expected > 0 N");
  EXPECT_NE(expect_throw_message(replace("PKY1 = -14.95", "PKY1 = 14.95")).find("PKY1 = 14.95: expected a cornering"),
            std::string::npos);
  EXPECT_NE(expect_throw_message("[UNITS]\nLENGTH = 'mm'\n" + base).find("[UNITS] LENGTH = 'mm': expected 'meter'"),
            std::string::npos);
  // MF 5.2 files need no PKY4.
  EXPECT_NO_THROW(MagicFormulaTyre::from_tir_text(replace("FITTYP = 61", "FITTYP = 6"), "t.tir"));
  EXPECT_THROW(MagicFormulaTyre::from_tir_file("/nonexistent.tir"), std::invalid_argument);
}

namespace {
std::string test_data(const std::string& name) {
  return std::string(TYREFRIC_SOURCE_DIR) + "/tests/data/tyres/" + name;
}
}  // namespace

// Real property files name their equations by PROPERTY_FILE_FORMAT, often without FITTYP.
TEST(MagicFormula, PropertyFileFormatSelectsTheEquations) {
  const std::string body =
      "[DIMENSION]\nUNLOADED_RADIUS = 0.313\n[VERTICAL]\nFNOMIN = 4000\n"
      "[LATERAL_COEFFICIENTS]\nPCY1 = 1.193\nPDY1 = -0.99\nPKY1 = -14.95\nPKY2 = 2.13\nPKY4 = 2\n"
      "[ALIGNING_COEFFICIENTS]\nQBZ1 = 8.964\nQCZ1 = 1.18\nQDZ1 = 0.1\n";
  const auto version = [&](const std::string& model) {
    return MagicFormulaTyre::from_tir_text("[MODEL]\n" + model + "\n" + body, "f.tir").coefficients().version;
  };
  EXPECT_EQ(version("PROPERTY_FILE_FORMAT = 'PAC2002'"), MagicFormulaVersion::mf52);
  EXPECT_EQ(version("PROPERTY_FILE_FORMAT = 'MF_05'"), MagicFormulaVersion::mf52);
  EXPECT_EQ(version("PROPERTY_FILE_FORMAT = 'PAC2006'"), MagicFormulaVersion::mf61);
  EXPECT_EQ(version("PROPERTY_FILE_FORMAT = 'MF_61'"), MagicFormulaVersion::mf61);
  EXPECT_EQ(version("PROPERTY_FILE_FORMAT = 'MF_62'"), MagicFormulaVersion::mf61);
  EXPECT_EQ(version("PROPERTY_FILE_FORMAT = 'MF_62'\nFITTYP = 62"), MagicFormulaVersion::mf61);
  EXPECT_EQ(version("PROPERTY_FILE_FORMAT = 'PAC2002'\nFITTYP = 6"), MagicFormulaVersion::mf52);
  EXPECT_EQ(version("FITTYP = 21"), MagicFormulaVersion::mf52);
  EXPECT_EQ(expect_throw_message("[MODEL]\nPROPERTY_FILE_FORMAT = 'PAC89'\n" + body),
            "test.tir:2: PROPERTY_FILE_FORMAT = 'PAC89': not supported; expected 'PAC2002' or 'MF_05' (MF 5.2 "
            "equations), 'PAC2006', 'MF_61' or 'MF_62' (MF 6.1 equations)");
  EXPECT_EQ(expect_throw_message("[MODEL]\nPROPERTY_FILE_FORMAT = 'PAC2002'\nFITTYP = 61\n" + body),
            "test.tir: FITTYP = 61 and PROPERTY_FILE_FORMAT = 'PAC2002' name different Magic Formula versions");
  EXPECT_NE(expect_throw_message("[MODEL]\n" + body).find("neither FITTYP nor PROPERTY_FILE_FORMAT"),
            std::string::npos);
  EXPECT_NE(expect_throw_message("[MODEL]\nFITTYP = 61\nTYRESIDE = 'UP'\n" + body).find("TYRESIDE = 'UP'"),
            std::string::npos);
}

// Project Chrono's Sedan PAC2002 file, unmodified (tests/data/tyres/SOURCES.md): no FITTYP, LFZO = 0.81.
// MF 5.2 documentation writes the trail peak Dt = Fz (R0/FNOMIN)(QDZ1 + QDZ2 dfz) LTR; Chrono's
// ChPac02Tire uses R0/(FNOMIN LFZO), 1/0.81 = 1.23 times larger. We follow the documentation.
TEST(MagicFormula, SedanPac2002TrailPeakUsesR0OverFnomin) {
  const MagicFormulaTyre tyre = MagicFormulaTyre::from_tir_file(test_data("Sedan_Pac02Tire.tir"));
  const auto& c = tyre.coefficients();
  EXPECT_EQ(c.version, MagicFormulaVersion::mf52);
  EXPECT_EQ(c.measured_side, TyreSide::left);
  EXPECT_DOUBLE_EQ(c.lfzo, 0.81);
  const double fz = 4000.0;
  const double fz0p = 4850.0 * 0.81;
  const double dfz = (fz - fz0p) / fz0p;
  const double sht = 0.0047326 + 0.0026687 * dfz;
  const double dt = fz * (0.344 / 4850.0) * (0.093509 - 0.0092183 * dfz);  // 26.5 mm
  // At alpha_t = 0 (alpha_ISO = atan(-Sht), i.e. our alpha = atan(Sht)) the trail is Dt cos(alpha).
  const double alpha = std::atan(sht);
  const auto r = tyre.evaluate(alpha, fz);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.pneumatic_trail, dt * std::cos(alpha), 1e-12);
  EXPECT_NEAR(dt, 0.02648, 1e-5);
  EXPECT_NEAR(c.pty1, 2.1439, 1e-12);
  EXPECT_NEAR(c.pty2, 1.9829, 1e-12);
}

// Mounted on the other side the tyre is its mirror image: Fy(a) -> -Fy(-a), Mz(a) -> -Mz(-a).
TEST(MagicFormula, MountedOnTheOtherSideIsTheMirrorImage) {
  const MagicFormulaTyre left = MagicFormulaTyre::from_tir_file(test_data("Sedan_Pac02Tire.tir"));
  const MagicFormulaTyre right = left.mounted_on(TyreSide::right);
  EXPECT_EQ(right.coefficients().measured_side, TyreSide::right);
  EXPECT_DOUBLE_EQ(right.coefficients().pey3, -left.coefficients().pey3);
  EXPECT_EQ(left.mounted_on(TyreSide::left).coefficients().pey3, left.coefficients().pey3);
  double asymmetry = 0.0;
  for (double a_deg : {-8.0, -3.0, -0.5, 0.0, 0.7, 2.0, 6.0}) {
    for (double fz : {2500.0, 4850.0, 7000.0}) {
      const auto l = left.evaluate(-deg(a_deg), fz, 0.8);
      const auto r = right.evaluate(deg(a_deg), fz, 0.8);
      EXPECT_NEAR(r.fy, -l.fy, 1e-9 * std::fabs(l.fy) + 1e-9);
      EXPECT_NEAR(r.mz, -l.mz, 1e-9 * std::fabs(l.mz) + 1e-9);
      asymmetry = std::max(asymmetry, std::fabs(left.evaluate(deg(a_deg), fz, 0.8).fy + l.fy));
    }
  }
  EXPECT_GT(asymmetry, 50.0);  // the file is asymmetric, so the identity above is not trivial
  const MagicFormulaTyre back = right.mounted_on(TyreSide::left);
  EXPECT_DOUBLE_EQ(back.coefficients().qhz1, left.coefficients().qhz1);
}
