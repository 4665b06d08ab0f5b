#include "tyrefric/tyre/magic_formula.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace tyrefric::tyre {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFrictionDecayA = 10.0;  // A_mu of Pacejka 2012 eq. 4.E8 (degressive lambda'_mu)

std::string format_double(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string upper(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

struct TirEntry {
  std::string section;
  std::string text;  // the value as written (strings without quotes)
  bool is_string = false;
  double number = 0.0;
  int line = 0;
};

// The standard property-file layout: `[SECTION]` headers, `KEY = value $comment` lines,
// `!` / `$` comment lines. The first occurrence of a key wins.
std::map<std::string, TirEntry> parse_tir(const std::string& text, const std::string& source) {
  std::map<std::string, TirEntry> entries;
  std::istringstream in(text);
  std::string raw, section;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string line = raw;
    if (const auto dollar = line.find('$'); dollar != std::string::npos) line.erase(dollar);
    line = trim(line);
    if (line.empty() || line[0] == '!') continue;
    if (line[0] == '[') {
      const auto close = line.find(']');
      if (close == std::string::npos) {
        throw std::invalid_argument(source + ":" + std::to_string(line_no) + ": section header '" + line +
                                    "' has no closing ']'");
      }
      section = upper(trim(line.substr(1, close - 1)));
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;  // free text (e.g. table rows of other sections): not ours
    TirEntry entry;
    entry.section = section;
    entry.line = line_no;
    const std::string key = upper(trim(line.substr(0, eq)));
    std::string value = trim(line.substr(eq + 1));
    if (!value.empty() && (value[0] == '\'' || value[0] == '"')) {
      const char quote = value[0];
      const auto end = value.find(quote, 1);
      entry.is_string = true;
      entry.text = value.substr(1, end == std::string::npos ? std::string::npos : end - 1);
    } else {
      entry.text = value;
      errno = 0;
      char* end = nullptr;
      entry.number = std::strtod(value.c_str(), &end);
      if (value.empty() || end == value.c_str() || !trim(std::string(end)).empty() || errno == ERANGE ||
          !std::isfinite(entry.number)) {
        throw std::invalid_argument(source + ":" + std::to_string(line_no) + ": " + key + " = '" + value +
                                    "': expected a finite number");
      }
    }
    entries.emplace(key, std::move(entry));
  }
  return entries;
}

class TirReader {
 public:
  TirReader(std::map<std::string, TirEntry> entries, std::string source)
      : entries_(std::move(entries)), source_(std::move(source)) {}

  double required(const char* key) const {
    const auto it = entries_.find(key);
    if (it == entries_.end()) throw std::invalid_argument(source_ + ": " + key + " is missing");
    if (it->second.is_string) {
      throw std::invalid_argument(source_ + ":" + std::to_string(it->second.line) + ": " + key + " = '" +
                                  it->second.text + "': expected a number");
    }
    return it->second.number;
  }
  double optional(const char* key, double fallback) const {
    return entries_.count(key) ? required(key) : fallback;
  }
  const TirEntry* find(const char* key) const {
    const auto it = entries_.find(key);
    return it == entries_.end() ? nullptr : &it->second;
  }
  const std::string& source() const { return source_; }

 private:
  std::map<std::string, TirEntry> entries_;
  std::string source_;
};

void require_unit(const TirReader& tir, const char* key, const char* expected) {
  const TirEntry* e = tir.find(key);
  if (e && upper(e->text) != upper(expected)) {
    throw std::invalid_argument(tir.source() + ":" + std::to_string(e->line) + ": [UNITS] " + key + " = '" +
                                e->text + "': expected '" + expected + "' (no unit conversion is done)");
  }
}

void check(bool ok, const char* key, double value, const char* expectation) {
  if (!ok) {
    throw std::invalid_argument(std::string("Magic Formula coefficient ") + key + " = " + format_double(value) +
                                ": expected " + expectation);
  }
}

double sgn(double v) noexcept { return (v > 0.0) - (v < 0.0); }

// Divide keeping the sign of the denominator away from zero (Pacejka's epsilon terms).
double safe_div(double num, double den) noexcept {
  constexpr double kEps = 1e-9;
  if (std::fabs(den) < kEps) den = (den < 0.0 ? -kEps : kEps);
  return num / den;
}

// Which equations a file's coefficients belong to. FITTYP (6/21: MF 5.2, 61/62: MF 6.1/6.2)
// when present; otherwise PROPERTY_FILE_FORMAT, as written by tools that omit FITTYP:
// 'PAC2002' and 'MF_05' are the MF 5.2 family, 'PAC2006', 'MF_61' and 'MF_62' the MF 6.x one.
// MF 6.2 differs from 6.1 only in terms this evaluator does not use (pressure, combined slip,
// turn slip), so it is evaluated with the MF 6.1 equations. When both lines are present they
// must agree.
MagicFormulaVersion equations_of(const TirReader& tir) {
  std::optional<MagicFormulaVersion> from_fittyp, from_format;
  std::string fittyp_text;
  if (const TirEntry* f = tir.find("FITTYP")) {
    const double fittyp = tir.required("FITTYP");
    fittyp_text = format_double(fittyp);
    if (fittyp == 6.0 || fittyp == 21.0) {
      from_fittyp = MagicFormulaVersion::mf52;
    } else if (fittyp == 61.0 || fittyp == 62.0) {
      from_fittyp = MagicFormulaVersion::mf61;
    } else {
      throw std::invalid_argument(tir.source() + ":" + std::to_string(f->line) + ": FITTYP = " + fittyp_text +
                                  ": not supported; expected 6 or 21 (MF 5.2), 61 (MF 6.1) or 62 (MF 6.2)");
    }
  }
  const TirEntry* format = tir.find("PROPERTY_FILE_FORMAT");
  if (format) {
    const std::string v = upper(format->text);
    if (v == "PAC2002" || v == "MF_05") {
      from_format = MagicFormulaVersion::mf52;
    } else if (v == "PAC2006" || v == "MF_61" || v == "MF_62") {
      from_format = MagicFormulaVersion::mf61;
    } else {
      throw std::invalid_argument(tir.source() + ":" + std::to_string(format->line) + ": PROPERTY_FILE_FORMAT = '" +
                                  format->text +
                                  "': not supported; expected 'PAC2002' or 'MF_05' (MF 5.2 equations), "
                                  "'PAC2006', 'MF_61' or 'MF_62' (MF 6.1 equations)");
    }
  }
  if (from_fittyp && from_format && *from_fittyp != *from_format) {
    throw std::invalid_argument(tir.source() + ": FITTYP = " + fittyp_text + " and PROPERTY_FILE_FORMAT = '" +
                                format->text + "' name different Magic Formula versions");
  }
  if (from_fittyp) return *from_fittyp;
  if (from_format) return *from_format;
  throw std::invalid_argument(tir.source() + ": neither FITTYP nor PROPERTY_FILE_FORMAT is given (expected e.g. "
                              "FITTYP = 61 or PROPERTY_FILE_FORMAT = 'PAC2002')");
}

}  // namespace

MagicFormulaTyre::MagicFormulaTyre(const MagicFormulaCoefficients& c) : c_(c) {
  const std::pair<const char*, double> all[] = {
      {"FNOMIN", c.fnomin}, {"UNLOADED_RADIUS", c.unloaded_radius}, {"PCY1", c.pcy1}, {"PDY1", c.pdy1},
      {"PDY2", c.pdy2}, {"PEY1", c.pey1}, {"PEY2", c.pey2}, {"PEY3", c.pey3}, {"PKY1", c.pky1},
      {"PKY2", c.pky2}, {"PKY4", c.pky4}, {"PHY1", c.phy1}, {"PHY2", c.phy2}, {"PVY1", c.pvy1},
      {"PVY2", c.pvy2}, {"QBZ1", c.qbz1}, {"QBZ2", c.qbz2}, {"QBZ3", c.qbz3}, {"QBZ9", c.qbz9},
      {"QBZ10", c.qbz10}, {"QCZ1", c.qcz1}, {"QDZ1", c.qdz1}, {"QDZ2", c.qdz2}, {"QDZ6", c.qdz6},
      {"QDZ7", c.qdz7}, {"QEZ1", c.qez1}, {"QEZ2", c.qez2}, {"QEZ3", c.qez3}, {"QEZ4", c.qez4},
      {"QHZ1", c.qhz1}, {"QHZ2", c.qhz2}, {"LFZO", c.lfzo}, {"LCY", c.lcy}, {"LMUY", c.lmuy},
      {"LEY", c.ley}, {"LKY", c.lky}, {"LHY", c.lhy}, {"LVY", c.lvy}, {"LTR", c.ltr}, {"LRES", c.lres}};
  for (const auto& [key, value] : all) check(std::isfinite(value), key, value, "a finite number");
  check(c.fnomin > 0.0, "FNOMIN", c.fnomin, "> 0 N");
  check(c.unloaded_radius > 0.0, "UNLOADED_RADIUS", c.unloaded_radius, "> 0 m");
  check(c.pcy1 > 0.0, "PCY1", c.pcy1, "> 0 (shape factor Cy)");
  check(c.pdy1 != 0.0, "PDY1", c.pdy1, "!= 0 (peak friction)");
  check(c.pky2 != 0.0, "PKY2", c.pky2, "!= 0 (load at the cornering-stiffness peak)");
  check(c.qcz1 > 0.0, "QCZ1", c.qcz1, "> 0 (shape factor Ct)");
  check(c.lfzo > 0.0, "LFZO", c.lfzo, "> 0");
  check(c.lmuy > 0.0, "LMUY", c.lmuy, "> 0");
  check(c.lcy > 0.0, "LCY", c.lcy, "> 0");
  // ISO sign convention: at nominal load a positive ISO slip angle must give a negative
  // cornering stiffness Kya (eq. 4.E25); files in another convention would flip every sign.
  const double kya_nominal = c.pky1 * std::sin(c.pky4 * std::atan(1.0 / c.pky2)) * c.lky;
  check(kya_nominal < 0.0, "PKY1", c.pky1,
        "a cornering stiffness PKY1*FNOMIN*sin(PKY4*atan(1/PKY2))*LKY < 0 at nominal load (ISO sign convention)");
}

MagicFormulaTyre MagicFormulaTyre::from_tir_text(const std::string& text, const std::string& source) {
  const TirReader tir(parse_tir(text, source), source);
  require_unit(tir, "LENGTH", "meter");
  require_unit(tir, "FORCE", "newton");
  require_unit(tir, "ANGLE", "radian");
  MagicFormulaCoefficients c;
  c.version = equations_of(tir);
  if (const TirEntry* side = tir.find("TYRESIDE")) {
    const std::string v = upper(side->text);
    if (v != "LEFT" && v != "RIGHT") {
      throw std::invalid_argument(source + ":" + std::to_string(side->line) + ": TYRESIDE = '" + side->text +
                                  "': expected 'LEFT' or 'RIGHT'");
    }
    c.measured_side = v == "LEFT" ? TyreSide::left : TyreSide::right;
  }
  c.fnomin = tir.required("FNOMIN");
  c.unloaded_radius = tir.required("UNLOADED_RADIUS");
  c.pcy1 = tir.required("PCY1");
  c.pdy1 = tir.required("PDY1");
  c.pdy2 = tir.optional("PDY2", 0.0);
  c.pey1 = tir.optional("PEY1", 0.0);
  c.pey2 = tir.optional("PEY2", 0.0);
  c.pey3 = tir.optional("PEY3", 0.0);
  c.pky1 = tir.required("PKY1");
  c.pky2 = tir.required("PKY2");
  // MF 5.2 has the constant 2 in Kya (eq. 4.E25 of the 2006 edition); MF 6.1 fits it.
  c.pky4 = (c.version == MagicFormulaVersion::mf61) ? tir.required("PKY4") : 2.0;
  c.pty1 = tir.optional("PTY1", 0.0);
  c.pty2 = tir.optional("PTY2", 0.0);
  c.phy1 = tir.optional("PHY1", 0.0);
  c.phy2 = tir.optional("PHY2", 0.0);
  c.pvy1 = tir.optional("PVY1", 0.0);
  c.pvy2 = tir.optional("PVY2", 0.0);
  c.qbz1 = tir.required("QBZ1");
  c.qbz2 = tir.optional("QBZ2", 0.0);
  c.qbz3 = tir.optional("QBZ3", 0.0);
  c.qbz9 = tir.optional("QBZ9", 0.0);
  c.qbz10 = tir.optional("QBZ10", 0.0);
  c.qcz1 = tir.required("QCZ1");
  c.qdz1 = tir.required("QDZ1");
  c.qdz2 = tir.optional("QDZ2", 0.0);
  c.qdz6 = tir.optional("QDZ6", 0.0);
  c.qdz7 = tir.optional("QDZ7", 0.0);
  c.qez1 = tir.optional("QEZ1", 0.0);
  c.qez2 = tir.optional("QEZ2", 0.0);
  c.qez3 = tir.optional("QEZ3", 0.0);
  c.qez4 = tir.optional("QEZ4", 0.0);
  c.qhz1 = tir.optional("QHZ1", 0.0);
  c.qhz2 = tir.optional("QHZ2", 0.0);
  c.lfzo = tir.optional("LFZO", 1.0);
  c.lcy = tir.optional("LCY", 1.0);
  c.lmuy = tir.optional("LMUY", 1.0);
  c.ley = tir.optional("LEY", 1.0);
  c.lky = tir.optional("LKY", 1.0);
  c.lhy = tir.optional("LHY", 1.0);
  c.lvy = tir.optional("LVY", 1.0);
  c.ltr = tir.optional("LTR", 1.0);
  c.lres = tir.optional("LRES", 1.0);
  c.lsgal = tir.optional("LSGAL", 1.0);
  try {
    return MagicFormulaTyre(c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
}

MagicFormulaTyre MagicFormulaTyre::mounted_on(TyreSide side) const {
  if (side == c_.measured_side) return *this;
  // The tyre seen in the mirror y -> -y: Fy(alpha) -> -Fy(-alpha), Mz(alpha) -> -Mz(-alpha).
  // In the pure-lateral equations that is the sign of every shift and asymmetry term (the list
  // of Project Chrono's ChPac02Tire, restricted to the coefficients evaluated here).
  MagicFormulaCoefficients m = c_;
  for (double* v : {&m.pey3, &m.phy1, &m.phy2, &m.pvy1, &m.pvy2, &m.qdz6, &m.qdz7, &m.qez4, &m.qhz1, &m.qhz2}) {
    *v = -*v;
  }
  m.measured_side = side;
  return MagicFormulaTyre(m);
}

MagicFormulaTyre MagicFormulaTyre::from_tir_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("property file '" + path + "' cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  return from_tir_text(text.str(), path);
}

double MagicFormulaTyre::friction_coefficient(double fz, double friction_scaling) const noexcept {
  const double fz0p = c_.fnomin * c_.lfzo;
  const double dfz = (fz - fz0p) / fz0p;
  const double mu = std::fabs(c_.pdy1 + c_.pdy2 * dfz) * c_.lmuy * friction_scaling;
  return std::isfinite(mu) ? mu : 0.0;
}

MagicFormulaLateral MagicFormulaTyre::evaluate(double slip_angle, double fz,
                                               double friction_scaling) const noexcept {
  MagicFormulaLateral out;
  if (!std::isfinite(slip_angle) || !std::isfinite(fz) || !std::isfinite(friction_scaling) || fz <= 0.0 ||
      friction_scaling <= 0.0 || std::fabs(slip_angle) >= 0.5 * kPi) {
    return out;
  }
  const bool mf61 = c_.version == MagicFormulaVersion::mf61;
  const double alpha_iso = -slip_angle;          // property files use the ISO slip angle (header)
  const double alpha_star = std::tan(alpha_iso);  // eq. 4.E3, forward rolling (Vcx > 0)
  const double cos_alpha = std::cos(alpha_iso);
  const double fz0p = c_.fnomin * c_.lfzo;        // eq. 4.E1
  const double dfz = (fz - fz0p) / fz0p;          // eq. 4.E2a
  const double lmu_star = c_.lmuy * friction_scaling;  // eq. 4.E7 without speed dependence
  // MF 6.1 scales the vertical shifts degressively with friction (eq. 4.E8); MF 5.2 linearly.
  const double lmu_prime =
      mf61 ? kFrictionDecayA * lmu_star / (1.0 + (kFrictionDecayA - 1.0) * lmu_star) : lmu_star;

  // Lateral force, pure side slip (eqs. 4.E19-4.E30 at gamma = 0, no pressure terms).
  const double shy = (c_.phy1 + c_.phy2 * dfz) * c_.lhy;
  const double svy = fz * (c_.pvy1 + c_.pvy2 * dfz) * c_.lvy * lmu_prime;
  const double kya = c_.pky1 * fz0p * std::sin(c_.pky4 * std::atan(fz / (c_.pky2 * fz0p))) * c_.lky;
  const double alpha_y = alpha_star + shy;
  const double cy = c_.pcy1 * c_.lcy;
  const double mu_y = (c_.pdy1 + c_.pdy2 * dfz) * lmu_star;
  const double dy = mu_y * fz;
  // E <= 1 is a condition of the formula (ch. 4.3.2); clamp rather than extrapolate.
  const double ey = std::min(1.0, (c_.pey1 + c_.pey2 * dfz) * (1.0 - c_.pey3 * sgn(alpha_y)) * c_.ley);
  const double by = safe_div(kya, cy * dy);
  const double bay = by * alpha_y;
  const double fy = dy * std::sin(cy * std::atan(bay - ey * (bay - std::atan(bay)))) + svy;

  // Aligning moment, pure side slip (eqs. 4.E31-4.E49 at gamma = 0).
  const double sht = c_.qhz1 + c_.qhz2 * dfz;
  const double alpha_t = alpha_star + sht;
  const double shf = shy + safe_div(svy, kya);
  const double alpha_r = alpha_star + shf;
  const double bt = (c_.qbz1 + c_.qbz2 * dfz + c_.qbz3 * dfz * dfz) * c_.lky / lmu_star;
  const double ct = c_.qcz1;
  // MF 5.2 (PAC2002) writes R0/FNOMIN, MF 6.1 R0/Fz0' (eq. 4.E40); equal unless LFZO != 1.
  const double dt = fz * (c_.unloaded_radius / (mf61 ? fz0p : c_.fnomin)) * (c_.qdz1 + c_.qdz2 * dfz) * c_.ltr;
  const double et = std::min(
      1.0, (c_.qez1 + c_.qez2 * dfz + c_.qez3 * dfz * dfz) * (1.0 + c_.qez4 * (2.0 / kPi) * std::atan(bt * ct * alpha_t)));
  const double bat = bt * alpha_t;
  const double trail = dt * std::cos(ct * std::atan(bat - et * (bat - std::atan(bat)))) * cos_alpha;
  const double br = c_.qbz9 * c_.lky / lmu_star + c_.qbz10 * by * cy;
  const double dr = fz * c_.unloaded_radius * (c_.qdz6 + c_.qdz7 * dfz) * c_.lres * lmu_star;
  const double mzr = dr * std::cos(std::atan(br * alpha_r)) * cos_alpha;
  const double mz = -trail * fy + mzr;

  out.fy = fy;
  out.mz = mz;
  out.pneumatic_trail = trail;
  out.residual_torque = mzr;
  out.apparent_trail = (std::fabs(fy) > 1e-9) ? -mz / fy : 0.0;
  out.mu = std::fabs(mu_y);
  out.valid = std::isfinite(fy) && std::isfinite(mz) && std::isfinite(trail) && std::isfinite(mzr) &&
              std::isfinite(out.apparent_trail);
  if (!out.valid) out = MagicFormulaLateral{};
  return out;
}

}  // namespace tyrefric::tyre
