#include "tyrefric/estimator/monitors/left_right_consistency.hpp"

#include <cmath>
#include <limits>

#include "tyrefric/tyre/brush.hpp"

namespace tyrefric::estimator::monitors {
namespace {

constexpr double kMinAxleForce = 200.0;  // [N] below this no split can be judged

// K = Fy / ((1 + lambda + lambda^2) a^2) of one wheel carrying `fy` with aligning moment
// magnitude `m` (>= 0): lambda from t/a = m / (fy a) (docs/method.md 6 step 2). K rises with fy.
double stiffness_index(double fy, double m, double a, double* adhesion = nullptr) noexcept {
  if (!(fy > 0.0)) {
    if (adhesion) *adhesion = 1.0;
    return 0.0;
  }
  const double lambda = tyre::adhesion_from_trail(m / (fy * a));
  if (adhesion) *adhesion = lambda;
  return fy / ((1.0 + lambda + lambda * lambda) * a * a);
}

// Root of an increasing g on [lo, hi] with g(lo) <= 0 <= g(hi), to round-off: the Illinois variant
// of regula falsi, superlinear (about ten evaluations where bisection took sixty) and never more
// evaluations than that bisection; a step that would leave the bracket bisects instead.
template <class G>
double increasing_root(G g, double lo, double hi) noexcept {
  double g_lo = g(lo), g_hi = g(hi);
  if (!(g_lo < 0.0)) return g_lo == 0.0 ? lo : 0.5 * (lo + hi);
  if (!(g_hi > 0.0)) return g_hi == 0.0 ? hi : 0.5 * (lo + hi);
  int kept = 0;  // which end stayed on the last step: -1 lo, +1 hi
  for (int i = 0; i < 58; ++i) {
    double x = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    if (!(x > lo && x < hi)) break;  // the bracket is two adjacent doubles
    const double gx = g(x);
    if (gx < 0.0) {
      lo = x, g_lo = gx;
      if (kept == +1) g_hi *= 0.5;  // the same end kept twice: halve its weight (Illinois)
      kept = +1;
    } else if (gx > 0.0) {
      hi = x, g_hi = gx;
      if (kept == -1) g_lo *= 0.5;
      kept = -1;
    } else {
      return x;
    }
    if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * hi) break;
  }
  return 0.5 * (lo + hi);
}

// The force at which a wheel's K equals `target`: K(fy) is increasing with fy/3 <= K a^2 <= fy.
double force_for_index(double target, double m, double a) noexcept {
  return increasing_root([&](double f) noexcept { return stiffness_index(f, m, a) - target; }, target * a * a,
                         3.0 * target * a * a);
}

}  // namespace

LeftRightConsistencyMonitor::LeftRightConsistencyMonitor(const LeftRightConsistencyConfig& config,
                                                         double adhesion_min) noexcept
    : config_(config),
      filter_gain_(config.filter_time_constant_s),
      score_gain_(config.persistence_s),
      learn_gain_(config.learning_time_constant_s),
      adhesion_min_(adhesion_min),
      bristle_stiffness_(config.bristle_stiffness),
      debounce_(config.persistence_s, config.clear_s) {}

void LeftRightConsistencyMonitor::reset() noexcept {
  mu_[0] = mu_[1] = 0.0;
  age_[0] = age_[1] = 1e300;
  seen_[0] = seen_[1] = false;
  bristle_stiffness_ = config_.bristle_stiffness;
  consistency_score_ = 0.0;
  ever_classified_ = was_disagreeing_ = false;
  debounce_.reset();
  status_ = LeftRightStatus{};
}

double LeftRightConsistencyMonitor::stiffness_ratio(double mz_left, double a_left, double mz_right, double a_right,
                                                    double fy_front, double slip_angle_front,
                                                    double* split_left) const noexcept {
  const double force = std::fabs(fy_front);
  const double tan_alpha = std::fabs(std::tan(slip_angle_front));
  if (!(force >= kMinAxleForce) || !(tan_alpha >= std::tan(config_.min_slip_angle)) || !(a_left > 0.0) ||
      !(a_right > 0.0) || !std::isfinite(mz_left) || !std::isfinite(mz_right)) {
    return -1.0;
  }
  // Aligning moments oppose the slip (docs/method.md 0); a moment of the wrong sign counts as none.
  const double sign = fy_front > 0.0 ? 1.0 : -1.0;
  const double m_left = std::fmax(0.0, -sign * mz_left), m_right = std::fmax(0.0, -sign * mz_right);
  const double predicted = 2.0 / 3.0 * bristle_stiffness_ * tan_alpha;  // K from alpha_F [N/m^2]

  // The split s (left share) at which both wheels have the same K: K_left(s F) - K_right((1-s) F)
  // rises from -K_right(F) at s = 0 to K_left(F) at s = 1, so bisection finds the unique root.
  const double s = increasing_root(
      [&](double share) noexcept {
        return stiffness_index(share * force, m_left, a_left) - stiffness_index((1.0 - share) * force, m_right, a_right);
      },
      0.0, 1.0);
  double lambda_left = 1.0, lambda_right = 1.0;
  const double k_common = stiffness_index(s * force, m_left, a_left, &lambda_left);
  stiffness_index((1.0 - s) * force, m_right, a_right, &lambda_right);
  if (split_left) *split_left = s;

  const bool sliding_left = lambda_left < adhesion_min_, sliding_right = lambda_right < adhesion_min_;
  if (!sliding_left && !sliding_right) return k_common / predicted;

  // A fully sliding wheel only bounds K from above (its force is mu Fz, below what the slip
  // angle would give), so judge the axle force instead: the non-sliding wheel carries the force
  // at which its K is the predicted one, the sliding wheel anything in [0, predicted a^2].
  auto interval_ratio = [force](double lo_force, double hi_force) noexcept {
    if (force < lo_force) return force / lo_force;
    if (force > hi_force) return force / hi_force;
    return 1.0;
  };
  if (sliding_left && sliding_right) {
    return interval_ratio(0.0, predicted * (a_left * a_left + a_right * a_right));
  }
  const double m_carry = sliding_left ? m_right : m_left;
  const double a_carry = sliding_left ? a_right : a_left;
  const double a_slide = sliding_left ? a_left : a_right;
  const double carried = force_for_index(predicted, m_carry, a_carry);
  return interval_ratio(carried, carried + predicted * a_slide * a_slide);
}

LeftRightStatus LeftRightConsistencyMonitor::update(double dt, const WheelFrictionSample& left,
                                                    const WheelFrictionSample& right, double fy_front,
                                                    double slip_angle_front) noexcept {
  LeftRightStatus s;
  if (!config_.enabled) return s;
  if (!(dt >= 0.0)) dt = 0.0;
  const WheelFrictionSample* wheel[2] = {&left, &right};
  const double gain = filter_gain_(dt);
  bool fresh = true;
  for (int i = 0; i < 2; ++i) {
    age_[i] += dt;
    if (wheel[i]->valid && std::isfinite(wheel[i]->mu_potential)) {
      mu_[i] = seen_[i] ? mu_[i] + gain * (wheel[i]->mu_potential - mu_[i]) : wheel[i]->mu_potential;
      seen_[i] = true;
      age_[i] = 0.0;
    }
    fresh = fresh && seen_[i] && age_[i] <= config_.max_estimate_age_s;
  }
  const double diff = std::fabs(mu_[0] - mu_[1]);
  const bool disagreeing = fresh && diff > config_.disagreement_threshold;

  if (disagreeing) {
    if (!was_disagreeing_) {
      ever_classified_ = false;
      consistency_score_ = 0.0;
    }
    double split = 0.0;
    const double ratio = stiffness_ratio(left.mz, left.half_length, right.mz, right.half_length, fy_front,
                                         slip_angle_front, &split);
    if (ratio >= 0.0) {
      const double consistent = std::fabs(ratio - 1.0) <= config_.force_balance_tolerance_fraction ? 1.0 : 0.0;
      const double score_gain = score_gain_(dt);
      consistency_score_ = ever_classified_ ? consistency_score_ + score_gain * (consistent - consistency_score_) : consistent;
      ever_classified_ = true;
      s.classified = true;
      s.stiffness_ratio = ratio;
      s.split_left = split;
    }
  } else if (config_.learn_bristle_stiffness && fresh && diff < 0.5 * config_.disagreement_threshold && left.valid &&
             right.valid && std::fabs(slip_angle_front) >= config_.min_slip_angle && left.half_length > 0.0 &&
             right.half_length > 0.0) {
    // Both wheels agree: each K is (2/3) c_p |tan alpha_F| (brush model), so learn c_p from their mean.
    double k_sum = 0.0;
    bool usable = true;
    for (int i = 0; i < 2; ++i) {
      const double lam = wheel[i]->adhesion_fraction;
      usable = usable && lam > adhesion_min_ && lam < 1.0 && std::isfinite(wheel[i]->fy);
      k_sum += std::fabs(wheel[i]->fy) / ((1.0 + lam + lam * lam) * wheel[i]->half_length * wheel[i]->half_length);
    }
    if (usable) {
      const double observed = 1.5 * 0.5 * k_sum / std::fabs(std::tan(slip_angle_front));
      const double learn_gain = learn_gain_(dt);
      bristle_stiffness_ += learn_gain * (observed - bristle_stiffness_);
      // A learned value far from the configured one is more likely a bad stretch than a new tyre.
      bristle_stiffness_ = std::fmin(std::fmax(bristle_stiffness_, 0.25 * config_.bristle_stiffness),
                                     4.0 * config_.bristle_stiffness);
    }
  }
  was_disagreeing_ = disagreeing;

  s.disagreement = debounce_.update(disagreeing, dt);
  if (s.disagreement) {
    s.mu_split = ever_classified_ && consistency_score_ >= 0.5;
    s.inconsistent = !s.mu_split;
  }
  s.mu_left = mu_[0];
  s.mu_right = mu_[1];
  s.bristle_stiffness = bristle_stiffness_;
  status_ = s;
  return s;
}

}  // namespace tyrefric::estimator::monitors
