#include "tyrefric/tyre/characteristic.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tyrefric::tyre {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

bool finite(double v) noexcept { return std::isfinite(v); }

InversionResult checked(const InversionResult& r) noexcept {
  const bool ok = finite(r.adhesion_fraction) && finite(r.trail) && finite(r.transition_point) &&
                  finite(r.mu_potential_mz) && finite(r.mu_potential_fy) && finite(r.mu_used) &&
                  finite(r.mu_available) && finite(r.mu_potential_std);
  return ok ? r : InversionResult{};
}

constexpr std::size_t kMinPoints = 4;        // per curve
constexpr std::size_t kMinBranchPoints = 3;  // on the monotonic branch
constexpr int kMaxFixedPointIterations = 12; // mu dependence is weak: converges in a few

}  // namespace

TyreCharacteristic TyreCharacteristic::table(const CharacteristicTableData& data) {
  const std::string& name = data.name;
  if (!(finite(data.min_slope) && data.min_slope >= 0.0)) {
    throw std::invalid_argument(name + ": min_slope = " + num(data.min_slope) + ": expected a finite value >= 0 m");
  }
  if (data.curves.empty()) throw std::invalid_argument(name + ": no curves; expected at least one per load");
  TyreCharacteristic out;
  out.kind_ = Kind::table;
  bool any_signed = false, any_unsigned = false, has_pos = false, has_neg = false;
  for (std::size_t i = 0; i < data.curves.size(); ++i) {
    const CharacteristicCurve& in = data.curves[i];
    const std::string label = name + ": curve " + std::to_string(i) + " (Fz = " + num(in.load) + " N, mu = " +
                              num(in.mu) + ", fy_sign = " + std::to_string(in.fy_sign) + ")";
    if (!(finite(in.load) && in.load > 0.0)) throw std::invalid_argument(label + ": load: expected a finite value > 0 N");
    if (!(finite(in.mu) && in.mu > 0.0)) throw std::invalid_argument(label + ": mu: expected a finite value > 0");
    if (in.fy_sign < -1 || in.fy_sign > 1) throw std::invalid_argument(label + ": fy_sign: expected -1, 0 or +1");
    if (in.utilisation.size() != in.apparent_trail.size()) {
      throw std::invalid_argument(label + ": utilisation has " + std::to_string(in.utilisation.size()) +
                                  " points but apparent_trail has " + std::to_string(in.apparent_trail.size()));
    }
    const std::size_t n = in.utilisation.size();
    if (n < kMinPoints) {
      throw std::invalid_argument(label + ": too few points: " + std::to_string(n) + ", expected at least " +
                                  std::to_string(kMinPoints));
    }
    for (std::size_t k = 0; k < n; ++k) {
      const double u = in.utilisation[k], t = in.apparent_trail[k];
      if (!finite(u) || !finite(t)) {
        throw std::invalid_argument(label + ": point " + std::to_string(k) + " is not finite");
      }
      if (!(u > 0.0 && u <= 1.5)) {
        throw std::invalid_argument(label + ": utilisation[" + std::to_string(k) + "] = " + num(u) +
                                    ": expected 0 < u <= 1.5");
      }
      if (k > 0 && !(u > in.utilisation[k - 1])) {
        throw std::invalid_argument(label + ": utilisation is not strictly increasing at point " + std::to_string(k) +
                                    " (" + num(in.utilisation[k - 1]) + " then " + num(u) + ")");
      }
    }
    if (i > 0 && in.slip_angle.empty() != data.curves[0].slip_angle.empty()) {
      throw std::invalid_argument(label + ": slip_angle " + std::string(in.slip_angle.empty() ? "missing" : "given") +
                                  ", but curve 0 " + (in.slip_angle.empty() ? "has one" : "has none") +
                                  "; expected slip angles on every curve or on none");
    }
    if (!in.slip_angle.empty()) {
      if (in.slip_angle.size() != n) {
        throw std::invalid_argument(label + ": slip_angle has " + std::to_string(in.slip_angle.size()) +
                                    " points but utilisation has " + std::to_string(n));
      }
      for (std::size_t k = 0; k < n; ++k) {
        const double a = in.slip_angle[k];
        if (!(finite(a) && a > 0.0 && a < 1.5)) {
          throw std::invalid_argument(label + ": slip_angle[" + std::to_string(k) + "] = " + num(a) +
                                      ": expected 0 < |alpha| < 1.5 rad");
        }
        if (k > 0 && !(a > in.slip_angle[k - 1])) {
          throw std::invalid_argument(label + ": slip_angle is not strictly increasing at point " +
                                      std::to_string(k) + " (" + num(in.slip_angle[k - 1]) + " then " + num(a) + ")");
        }
      }
    }
    Curve c;
    c.load = in.load;
    c.mu = in.mu;
    c.u = in.utilisation;
    c.t = in.apparent_trail;
    c.alpha = in.slip_angle;
    // The monotonic branch: the decreasing run that ends at the curve's highest u.
    std::size_t first = n - 1;
    while (first > 0 && (c.t[first - 1] - c.t[first]) > data.min_slope * (c.u[first] - c.u[first - 1])) --first;
    if (n - first < kMinBranchPoints) {
      throw std::invalid_argument(label + ": apparent trail is flat or non-monotonic over the whole range of u (the "
                                  "decreasing run towards saturation has " + std::to_string(n - first) +
                                  " points, expected at least " + std::to_string(kMinBranchPoints) +
                                  " with -dT/du > min_slope)");
    }
    c.first = first;
    c.lo = c.u[first], c.hi = c.u[n - 1];
    {
      const double step = (c.u[n - 1] - c.u[0]) / static_cast<double>(n - 1);
      bool equal = true;
      for (std::size_t k = 1; equal && k < n; ++k) {
        equal = std::fabs(c.u[k] - c.u[k - 1] - step) <= 1e-6 * step;
      }
      c.inverse_step = equal ? 1.0 / step : 0.0;
    }
    // Fritsch-Butland slopes keep the Hermite interpolant monotonic on the branch.
    c.slope.assign(n, 0.0);
    for (std::size_t k = first; k < n; ++k) {
      const bool left = k > first, right = k + 1 < n;
      const double dl = left ? (c.t[k] - c.t[k - 1]) / (c.u[k] - c.u[k - 1]) : 0.0;
      const double dr = right ? (c.t[k + 1] - c.t[k]) / (c.u[k + 1] - c.u[k]) : 0.0;
      if (!left) { c.slope[k] = dr; continue; }
      if (!right) { c.slope[k] = dl; continue; }
      const double hl = c.u[k] - c.u[k - 1], hr = c.u[k + 1] - c.u[k];
      const double w1 = 2.0 * hr + hl, w2 = hr + 2.0 * hl;
      c.slope[k] = (w1 + w2) / (w1 / dl + w2 / dr);  // both negative on the branch
    }
    (in.fy_sign == 0 ? any_unsigned : any_signed) = true;
    if (in.fy_sign > 0) has_pos = true;
    if (in.fy_sign < 0) has_neg = true;
    out.curves_.push_back(std::move(c));
  }
  if (any_signed && any_unsigned) {
    throw std::invalid_argument(name + ": curves mix fy_sign 0 with +1/-1; expected all 0 or both +1 and -1");
  }
  if (any_signed && !(has_pos && has_neg)) {
    throw std::invalid_argument(name + ": curves for fy_sign " + std::string(has_pos ? "+1" : "-1") +
                                " only; a split table needs both +1 and -1");
  }
  out.split_by_sign_ = any_signed;
  out.force_curve_ = !data.curves[0].slip_angle.empty();
  // Sort curves by (side, load, mu) and group them by load.
  std::vector<std::size_t> order(out.curves_.size());
  std::vector<int> side(out.curves_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i, side[i] = data.curves[i].fy_sign < 0 ? 1 : 0;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Curve &ca = out.curves_[a], &cb = out.curves_[b];
    if (side[a] != side[b]) return side[a] < side[b];
    if (ca.load != cb.load) return ca.load < cb.load;
    return ca.mu < cb.mu;
  });
  std::vector<Curve> sorted;
  for (std::size_t i : order) sorted.push_back(out.curves_[i]);
  std::vector<int> sorted_side;
  for (std::size_t i : order) sorted_side.push_back(side[i]);
  out.curves_ = std::move(sorted);
  for (std::size_t i = 0; i < out.curves_.size(); ++i) {
    auto& groups = out.groups_[sorted_side[i]];
    const Curve& c = out.curves_[i];
    if (!groups.empty() && groups.back().load == c.load) {
      if (out.curves_[i - 1].mu == c.mu) {
        throw std::invalid_argument(name + ": two curves at Fz = " + num(c.load) + " N with the same mu = " +
                                    num(c.mu) + " and Fy sign");
      }
      groups.back().end = i + 1;
    } else {
      groups.push_back(LoadGroup{c.load, i, i + 1});
    }
  }
  if (out.split_by_sign_) {
    const auto& a = out.groups_[0];
    const auto& b = out.groups_[1];
    bool same = a.size() == b.size();
    for (std::size_t i = 0; same && i < a.size(); ++i) same = a[i].load == b[i].load;
    if (!same) throw std::invalid_argument(name + ": the Fy > 0 and Fy < 0 curves are at different loads");
  }
  out.max_mu_points_ = 0;
  for (const auto& groups : out.groups_)
    for (const auto& g : groups) out.max_mu_points_ = std::max(out.max_mu_points_, g.end - g.begin);
  if (data.required_load_min != 0.0 || data.required_load_max != 0.0) {
    const double lo = out.groups_[0].front().load, hi = out.groups_[0].back().load;
    if (!(data.required_load_min <= data.required_load_max)) {
      throw std::invalid_argument(name + ": required load range " + num(data.required_load_min) + " ... " +
                                  num(data.required_load_max) + " N is empty");
    }
    if (lo > data.required_load_min || hi < data.required_load_max) {
      throw std::invalid_argument(name + ": loads " + num(lo) + " ... " + num(hi) +
                                  " N do not cover the required range " + num(data.required_load_min) + " ... " +
                                  num(data.required_load_max) + " N");
    }
  }
  return out;
}

double TyreCharacteristic::lateral_force(double slip_angle, double fz, double mu) const noexcept {
  if (!force_curve_ || !finite(slip_angle) || !(fz > 0.0 && finite(fz)) || !(mu > 0.0 && finite(mu))) return 0.0;
  const double alpha = std::fabs(slip_angle);
  const Blend b = blend(slip_angle >= 0.0 ? 1 : -1, fz, mu);
  double u = 0.0;
  for (int j = 0; j < 2; ++j) {
    const double lw = (j == 0) ? 1.0 - b.load_weight : b.load_weight;
    for (int m = 0; m < 2; ++m) {
      const Curve* c = b.curve[2 * j + m];
      const double w = lw * b.weight[2 * j + m];
      if (c == nullptr || w == 0.0) continue;
      const double a = alpha * c->mu / mu;  // the slip this curve's friction needs for the same u
      double uc;
      if (a <= c->alpha.front()) {
        uc = c->u.front() * a / c->alpha.front();  // linear from the origin: the cornering stiffness
      } else if (a >= c->alpha.back()) {
        uc = c->u.back();  // the curve ends at the force peak: saturated
      } else {
        const auto it = std::upper_bound(c->alpha.begin(), c->alpha.end(), a);
        const std::size_t k = static_cast<std::size_t>(it - c->alpha.begin()) - 1;
        const double s = (a - c->alpha[k]) / (c->alpha[k + 1] - c->alpha[k]);
        uc = c->u[k] + s * (c->u[k + 1] - c->u[k]);
      }
      u += w * uc;
    }
  }
  const double magnitude = mu * fz * u;
  return slip_angle >= 0.0 ? magnitude : -magnitude;
}

double TyreCharacteristic::curve_value(const Curve& c, double u, double* derivative) noexcept {
  const std::size_t n = c.u.size();
  u = std::clamp(u, c.lo, c.hi);
  // The segment [u[k], u[k+1]) holding u, k in [first, n - 2] (the last segment holds u = hi).
  std::size_t k;
  if (c.inverse_step > 0.0) {
    // A guess from the equal spacing, then moved until it brackets u exactly as the binary search
    // would, whatever the rounding of the guess (the spacing is equal to 1e-6 only).
    const double guess = (u - c.u[0]) * c.inverse_step;
    k = guess > 0.0 ? static_cast<std::size_t>(guess) : 0;
    k = std::clamp(k, c.first, n - 2);
    while (k > c.first && u < c.u[k]) --k;
    while (k < n - 2 && u >= c.u[k + 1]) ++k;
  } else {
    const auto it = std::upper_bound(c.u.begin() + static_cast<std::ptrdiff_t>(c.first), c.u.end(), u);
    k = static_cast<std::size_t>(it - c.u.begin());
    k = (k == 0) ? 0 : k - 1;
    k = std::clamp(k, c.first, n - 2);
  }
  const double h = c.u[k + 1] - c.u[k];
  const double s = (u - c.u[k]) / h;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  if (derivative) {
    const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
    *derivative = (d00 * c.t[k] + d01 * c.t[k + 1]) / h + d10 * c.slope[k] + d11 * c.slope[k + 1];
  }
  return h00 * c.t[k] + h10 * h * c.slope[k] + h01 * c.t[k + 1] + h11 * h * c.slope[k + 1];
}

TyreCharacteristic::Blend TyreCharacteristic::blend(int side, double fz, double mu) const noexcept {
  Blend b;
  const auto& groups = groups_[(split_by_sign_ && side < 0) ? 1 : 0];
  if (groups.empty()) return b;
  // Linear over load, clamped at the table's ends.
  std::size_t lower = 0, upper = 0;
  if (fz <= groups.front().load) {
    lower = upper = 0;
  } else if (fz >= groups.back().load) {
    lower = upper = groups.size() - 1;
  } else {
    while (upper < groups.size() && groups[upper].load <= fz) ++upper;
    lower = upper - 1;
    b.load_span = groups[upper].load - groups[lower].load;
    b.load_weight = (fz - groups[lower].load) / b.load_span;
  }
  const std::size_t which[2] = {lower, upper};
  for (int j = 0; j < 2; ++j) {
    const LoadGroup& g = groups[which[j]];
    // Linear over mu within this load, clamped.
    std::size_t a = g.begin, c = g.begin;
    double w = 0.0;
    if (mu <= curves_[g.begin].mu) {
      a = c = g.begin;
    } else if (mu >= curves_[g.end - 1].mu) {
      a = c = g.end - 1;
    } else {
      c = g.begin;
      while (c < g.end && curves_[c].mu <= mu) ++c;
      a = c - 1;
      w = (mu - curves_[a].mu) / (curves_[c].mu - curves_[a].mu);
      b.mu_rate[j] = 1.0 / (curves_[c].mu - curves_[a].mu);
    }
    b.curve[2 * j] = &curves_[a];
    b.curve[2 * j + 1] = &curves_[c];
    b.weight[2 * j] = 1.0 - w;
    b.weight[2 * j + 1] = w;
  }
  // The blended branch runs between the weighted ends of the contributing branches: curves are
  // blended at the same relative position v along their branches (a morph, continuous in
  // the weights), so the blend is monotonic wherever each curve is.
  b.lo = b.hi = 0.0;
  for (int j = 0; j < 2; ++j) {
    const double lw = (j == 0) ? 1.0 - b.load_weight : b.load_weight;
    for (int m = 0; m < 2; ++m) {
      const Curve* cv = b.curve[2 * j + m];
      const double w = lw * b.weight[2 * j + m];
      b.lo += w * cv->lo;
      b.hi += w * cv->hi;
    }
  }
  return b;
}

double TyreCharacteristic::blend_value(const Blend& b, double u, double* d_du, double* d_dfz, double* d_dmu) noexcept {
  const double span = b.hi - b.lo;
  const double v = (span > 0.0) ? (u - b.lo) / span : 0.0;  // relative position on the branch
  double t_at[2] = {0, 0}, u_at[2] = {0, 0}, dt_dv = 0.0;
  double t_level[4] = {0, 0, 0, 0};  // each curve's value (for d/dmu)
  // A curve of weight 0 adds nothing, and a load clamped to the table's end (span 0) has no
  // second load: both are skipped, which changes no bit of the sums. d/dmu needs both levels'
  // values where the weights move with mu.
  const int loads = (b.load_span > 0.0) ? 2 : 1;
  for (int j = 0; j < loads; ++j) {
    const double lw = (j == 0) ? 1.0 - b.load_weight : b.load_weight;
    const bool moving = d_dmu != nullptr && b.mu_rate[j] != 0.0;
    for (int m = 0; m < 2; ++m) {
      const double w = b.weight[2 * j + m];
      if (w == 0.0 && !moving) continue;
      const Curve& c = *b.curve[2 * j + m];
      const double uc = c.lo + v * (c.hi - c.lo);
      double d = 0.0;
      const double value = curve_value(c, uc, &d);
      t_level[2 * j + m] = value;
      t_at[j] += w * value;
      u_at[j] += w * uc;
      dt_dv += lw * w * d * (c.hi - c.lo);
    }
  }
  const double lw = b.load_weight;
  const double slope = (span > 0.0) ? dt_dv / span : 0.0;
  if (d_du) *d_du = slope;
  // At fixed u: the change of t at fixed v, less the slope times the shift of u at fixed v.
  if (d_dfz) *d_dfz = (b.load_span > 0.0) ? ((t_at[1] - t_at[0]) - slope * (u_at[1] - u_at[0])) / b.load_span : 0.0;
  if (d_dmu) {
    // The weights move linearly with mu, and with them the blended branch's ends, so v at fixed u.
    double direct = 0.0, d_lo = 0.0, d_hi = 0.0;
    for (int j = 0; j < loads; ++j) {
      const double lw_j = (j == 0) ? 1.0 - lw : lw, rate = lw_j * b.mu_rate[j];
      if (rate == 0.0) continue;
      const Curve &c0 = *b.curve[2 * j], &c1 = *b.curve[2 * j + 1];
      direct += rate * (t_level[2 * j + 1] - t_level[2 * j]);
      d_lo += rate * (c1.lo - c0.lo);
      d_hi += rate * (c1.hi - c0.hi);
    }
    const double dv_dmu = (span > 0.0) ? -(d_lo + v * (d_hi - d_lo)) / span : 0.0;
    *d_dmu = direct + dt_dv * dv_dmu;
  }
  return (1.0 - lw) * t_at[0] + lw * t_at[1];
}

double TyreCharacteristic::start_utilisation(const Blend& b, double t) noexcept {
  double v = 0.0;
  const int loads = (b.load_span > 0.0) ? 2 : 1;
  for (int j = 0; j < loads; ++j) {
    const double lw = (loads == 1) ? 1.0 : (j == 0 ? 1.0 - b.load_weight : b.load_weight);
    for (int m = 0; m < 2; ++m) {
      const double w = lw * b.weight[2 * j + m];
      if (w == 0.0) continue;
      const Curve& c = *b.curve[2 * j + m];
      const auto begin = c.t.begin() + static_cast<std::ptrdiff_t>(c.first);
      // t falls along the branch: the first point at or below t closes the segment.
      const auto it = std::lower_bound(begin, c.t.end(), t, [](double tk, double x) { return tk > x; });
      double uc;
      if (it == begin) {
        uc = c.lo;
      } else if (it == c.t.end()) {
        uc = c.hi;
      } else {
        const std::size_t k = static_cast<std::size_t>(it - c.t.begin()) - 1;
        uc = c.u[k] + (c.t[k] - t) / (c.t[k] - c.t[k + 1]) * (c.u[k + 1] - c.u[k]);
      }
      v += w * (c.hi > c.lo ? (uc - c.lo) / (c.hi - c.lo) : 0.0);
    }
  }
  return b.lo + v * (b.hi - b.lo);
}

TyreCharacteristic::JointSolution TyreCharacteristic::solve_joint(int side, double fy, double fz, double t, double u,
                                                                  double u_min) const noexcept {
  // h(u) = T(u; Fz, mu(u)) - t with mu(u) = |Fy|/(u Fz): dh/du = T_u - T_mu mu/u. T falls with u
  // and hardly moves with mu, so h falls with u and Newton converges in a few steps; a step that
  // leaves the bracket or does not halve the one before is a bisection (rtsafe's safeguard). An
  // iterate off its own branch (the branch moves with mu) or a rising h: not solved here.
  JointSolution out;
  double a = 0.0, c = 2.0, previous_step = 2.0;
  for (int k = 0; k < 40; ++k) {
    const double mu = std::fabs(fy) / (u * fz);
    const Blend b = blend(side, fz, mu);
    if (!(u >= std::max(b.lo, u_min) && u <= b.hi)) return out;
    double d_du = 0.0, d_dfz = 0.0, d_dmu = 0.0;
    const double h = blend_value(b, u, &d_du, &d_dfz, &d_dmu) - t;
    const double dh = d_du - d_dmu * mu / u;
    if (!(dh < 0.0) || !finite(h)) return out;
    if (h > 0.0) a = u; else c = u;
    if (h == 0.0 || std::fabs(h) <= 1e-15 || c - a <= 1e-13 * std::max(1.0, c)) {
      out = {true, u, mu, d_du, d_dfz};
      return out;
    }
    double next = u - h / dh;
    const bool newton = next > a && next < c && std::fabs(next - u) <= 0.5 * previous_step;
    if (newton && std::fabs(next - u) <= 1e-10 * u) {
      // Quadratic convergence: the step just taken leaves an error of the order of its square, far
      // below round-off in mu; the slopes, read at u, are as good.
      out = {true, next, std::fabs(fy) / (next * fz), d_du, d_dfz};
      return out;
    }
    if (!newton) next = 0.5 * (a + c);
    previous_step = std::fabs(next - u);
    u = next;
  }
  return out;
}

double TyreCharacteristic::apparent_trail(double utilisation, double fz, double mu, int fy_sign) const noexcept {
  if (kind_ != Kind::table || !finite(utilisation) || !finite(fz) || !finite(mu)) return 0.0;
  const Blend b = blend(fy_sign, fz, mu);
  if (!(b.hi > b.lo) || utilisation < b.lo || utilisation > b.hi) return 0.0;
  return blend_value(b, utilisation, nullptr, nullptr);
}

TrailPrediction TyreCharacteristic::predict_trail(double utilisation, double fz, double mu, double half_length,
                                                  int fy_sign) const noexcept {
  TrailPrediction out;
  if (!finite(utilisation) || !finite(fz) || !finite(mu) || fz <= 0.0 || mu <= 0.0) return out;
  const double u = std::clamp(utilisation, 0.0, 1.0);
  if (kind_ == Kind::brush) {
    if (!finite(half_length) || half_length <= 0.0) return out;
    // t = a g(lambda), g = lambda^3/(1 + lambda + lambda^2), lambda = (1 - u)^(1/3) (docs/method.md 5),
    // so dt/du = -a (3 + 2 lambda + lambda^2) / (3 (1 + lambda + lambda^2)^2), finite at lambda = 0.
    const double l = std::cbrt(1.0 - u), q = 1.0 + l + l * l;
    out.trail = half_length * trail_over_length_from_adhesion(l);
    out.d_du = utilisation < 1.0 ? -half_length * (3.0 + 2.0 * l + l * l) / (3.0 * q * q) : 0.0;
    out.valid = true;
    return out;
  }
  const Blend b = blend(fy_sign, fz, mu);
  if (!(b.hi > b.lo)) return out;
  if (u < b.lo) {
    for (int k = 0; k < 4; ++k) {
      if (b.weight[k] > 0.0 && b.curve[k]->first > 0) return out;
    }
  }
  double d_du = 0.0;
  out.trail = blend_value(b, std::clamp(u, b.lo, b.hi), &d_du, nullptr);
  out.d_du = (u >= b.lo && u <= b.hi) ? d_du : 0.0;
  out.valid = finite(out.trail) && finite(out.d_du);
  return out;
}

TyreCharacteristic::Range TyreCharacteristic::observable_utilisation(double fz, double mu, int fy_sign) const noexcept {
  if (kind_ != Kind::table || !finite(fz) || !finite(mu)) return {};
  const Blend b = blend(fy_sign, fz, mu);
  if (!(b.hi > b.lo)) return {};
  return {b.lo, b.hi};
}

InversionResult TyreCharacteristic::invert(double fy, double mz, double fz, double half_length, double fx,
                                           const InversionSigma& sigma, const InversionLimits& limits,
                                           const InversionSigma* second_sigma) const noexcept {
  if (kind_ == Kind::brush) return brush_invert(fy, mz, fz, half_length, fx, sigma, limits, second_sigma);
  InversionResult out;
  if (!finite(fy) || !finite(mz) || !finite(fz) || !finite(fx) || fz <= 0.0) return out;  // invalid_input
  out.mu_used = std::hypot(fx, fy) / fz;  // docs/method.md 6 step 4
  if (std::fabs(fy) < limits.min_lateral_force) {
    out.adhesion_fraction = 1.0;
    out.regime = InversionRegime::full_adhesion;
    return out;
  }
  const double t = -mz / fy;
  out.trail = t;
  const int side = fy < 0.0 ? -1 : 1;
  // The brush's lambda limits in terms of utilisation, u = 1 - lambda^3 (docs/method.md 5).
  const double u_min = 1.0 - std::pow(limits.adhesion_max, 3);
  const double u_sat = 1.0 - std::pow(limits.adhesion_min, 3);
  const bool mu_axis = max_mu_points() > 1;
  // Start the fixed point in the middle of the table's mu range at the nearest load.
  const Blend start = blend(side, fz, 0.0);
  const Blend end = blend(side, fz, 1e300);
  double mu = 0.5 * (start.curve[0]->mu + end.curve[1]->mu);
  // Where the sample lies relative to the monotonic branch of T(.; Fz, mu).
  enum class Place { inside, above, below, none } place = Place::none;
  double u = 0.0, d_du = 0.0, d_dfz = 0.0, t_hi = 0.0;
  double prev_mu = 0.0, prev_residual = 0.0;
  for (int iter = 0; iter < kMaxFixedPointIterations; ++iter) {
    const Blend b = blend(side, fz, mu);
    const double lo = std::max(b.lo, u_min), hi = b.hi;
    if (!(hi > lo)) {
      place = Place::none;
      break;
    }
    // Where the sample lies: above the branch (t > T(lo)), below it (t < T(hi)) or on it. From a
    // previous pass's u inside the bracket the first Newton evaluation T(u) comes first and tells
    // which end can matter (T is strictly decreasing on [lo, hi]), so only that end is evaluated;
    // the decisions and iterates are those of evaluating both ends first.
    const bool warm = place == Place::inside && u > lo && u < hi;
    double f = 0.0;
    bool have_f = false;
    if (warm) {
      f = blend_value(b, u, &d_du, &d_dfz) - t;
      have_f = true;
    }
    bool above = false, below = false;
    double t_lo = 0.0;
    if (!warm || f < 0.0) {
      t_lo = blend_value(b, lo, nullptr, nullptr);
      above = t > t_lo;
    }
    if (!above && (!warm || f > 0.0)) {
      t_hi = blend_value(b, hi, nullptr, nullptr);
      below = t < t_hi;
    }
    if (above) {
      place = Place::above, u = lo;  // keep iterating: another mu level may have the sample on its branch
    } else if (below) {
      place = Place::below, u = hi;
    } else {
      // T is strictly decreasing on [lo, hi]: Newton, kept inside the bracket, from the previous
      // pass's u (the fixed point moves it little) or else from the chord.
      double a = lo, c = hi;
      if (!warm) u = (t_lo > t_hi) ? lo + (t_lo - t) / (t_lo - t_hi) * (hi - lo) : 0.5 * (lo + hi);
      if (!warm && mu_axis) {
        // The fixed point's limit solved directly: one Newton over u with mu = |Fy|/(u Fz) moving
        // along, from the curves' own inverses (about 5 blend evaluations; the passes took 3-5 of
        // 3-5 each). Where it cannot stay on the branch, the passes below decide, as before.
        const double start = start_utilisation(b, t);
        const JointSolution joint = solve_joint(side, fy, fz, t, start > lo && start < hi ? start : u, u_min);
        if (joint.solved) {
          u = joint.u, mu = joint.mu, d_du = joint.d_du, d_dfz = joint.d_dfz;
          place = Place::inside;
          break;
        }
      }
      // Converged only on the residual or a collapsed bracket: a step-size test alone stops early
      // where the blended derivative overstates the slope. A Newton step that leaves the bracket,
      // or is not at most half the step before it (so not converging fast), is replaced by
      // bisection (rtsafe's safeguard), so the loop always makes progress. Testing the bracket
      // width instead bisected every other step: Newton closes in from one side, so the bracket
      // rarely halves, and a pass took about 18 evaluations instead of 5.
      double previous_step = c - a;
      bool at_u = false;  // d_du, d_dfz were evaluated at u
      for (int k = 0; k < 100; ++k) {
        if (!have_f) f = blend_value(b, u, &d_du, &d_dfz) - t;
        have_f = false;
        at_u = true;
        if (f == 0.0) break;
        if (f > 0.0) a = u; else c = u;
        if (c - a <= 1e-13 * std::max(1.0, c) || std::fabs(f) <= 1e-15) break;
        double next = (d_du < 0.0) ? u - f / d_du : 0.5 * (a + c);
        if (!(next > a && next < c) || std::fabs(next - u) > 0.5 * previous_step) next = 0.5 * (a + c);
        previous_step = std::fabs(next - u);
        u = next;
        at_u = false;
      }
      place = Place::inside;
      if (!at_u) blend_value(b, u, &d_du, &d_dfz);
    }
    const double mu_next = std::fabs(fy) / (u * fz);
    const double residual = mu_next - mu;
    const bool converged = !mu_axis || std::fabs(residual) <= 1e-6 * mu;
    // Secant on residual(mu) = g(mu) - mu once two iterates exist (superlinear instead of the
    // plain iteration's linear rate); fall back to the plain step when the secant is unsafe.
    double mu_new = mu_next;
    if (iter > 0 && residual != prev_residual) {
      const double secant = mu - residual * (mu - prev_mu) / (residual - prev_residual);
      if (secant > 0.5 * mu_next && secant < 2.0 * mu_next) mu_new = secant;
    }
    prev_mu = mu, prev_residual = residual;
    if (converged) {
      mu = mu_next;
      break;
    }
    mu = mu_new;
  }
  if (place == Place::none || place == Place::above) {  // above the monotonic branch: not observable
    out.adhesion_fraction = 1.0;
    out.regime = InversionRegime::full_adhesion;
    return out;
  }
  if (place == Place::below && t < 0.0 && t_hi >= 0.0) {
    out.regime = InversionRegime::inconsistent_sign;
    return out;
  }
  if (place == Place::below) u = 1.0;  // beyond the branch's end: the tyre is at its limit
  // A non-finite second sigma reads 0: what checked() made of a second inversion that produced it.
  const auto with_second = [&](auto std_for) noexcept {
    out.mu_potential_std = std_for(sigma);
    if (second_sigma) {
      const double second = std_for(*second_sigma);
      out.mu_potential_second_std = finite(second) ? second : 0.0;
    }
  };
  if (u > u_sat || !(d_du < 0.0)) {
    // At the limit the whole force is the potential (docs/method.md 6); Fy route only.
    out.regime = InversionRegime::full_sliding;
    out.adhesion_fraction = 0.0;
    out.mu_potential_fy = out.mu_used;
    with_second([&](const InversionSigma& s) noexcept { return out.mu_used * std::hypot(s.fy / fy, s.fz / fz); });
    return checked(out);
  }
  const double lambda = std::cbrt(std::max(0.0, 1.0 - u));
  out.regime = InversionRegime::partial_sliding;
  out.adhesion_fraction = lambda;
  out.transition_point = (finite(half_length) && half_length > 0.0) ? half_length * (1.0 - 2.0 * lambda) : 0.0;
  out.mu_potential_fy = mu;
  out.mu_potential_mz = mu;  // one route: mu = |Fy|/(u Fz) with u from t_app = -Mz/Fy
  out.mu_available = mu - out.mu_used;
  // d ln mu = d ln|Fy| - d ln u - d ln Fz, u = T^-1(t; Fz), t = -Mz/Fy (first order;
  // the weak mu dependence of T is left out).
  const double k = 1.0 / (fy * u * d_du);
  const double j_fy = 1.0 / fy + t * k;
  const double j_mz = k;
  const double j_fz = -1.0 / fz + d_dfz / (u * d_du);
  with_second([&](const InversionSigma& s) noexcept {
    return mu * std::sqrt(std::pow(j_fy * s.fy, 2) + std::pow(j_mz * s.mz, 2) + std::pow(j_fz * s.fz, 2));
  });
  return checked(out);
}

}  // namespace tyrefric::tyre
