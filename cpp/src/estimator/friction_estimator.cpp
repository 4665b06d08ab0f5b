#include "tyrefric/estimator/friction_estimator.hpp"

#include <cmath>
#include <limits>

#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/detail/interpolation.hpp"
#include "tyrefric/vehicle/bicycle_model.hpp"
#include "tyrefric/vehicle/lateral_force_split.hpp"
#include "tyrefric/vehicle/velocity.hpp"

namespace tyrefric::estimator {
namespace {

bool finite(double v) noexcept { return std::isfinite(v); }
double or_zero(double v) noexcept { return finite(v) ? v : 0.0; }

constexpr std::uint32_t kCommonSignals =
    signal_bit(Signal::t) | signal_bit(Signal::steering_wheel_angle) | signal_bit(Signal::ay) |
    signal_bit(Signal::yaw_rate) | signal_bit(Signal::vx_sensor) | signal_bit(Signal::vy_sensor);

tyre::ContactLength make_contact_length(const EstimatorConfig& c) {
  if (c.tyre.half_length_source == tyre::HalfLengthSource::effective_trail) {
    return tyre::ContactLength(tyre::HalfLengthSource::effective_trail, *c.tyre.zero_slip_trail, "tyre.zero_slip_trail");
  }
  return tyre::ContactLength(tyre::HalfLengthSource::footprint, c.tyre.footprint, "tyre.footprint");
}

vehicle::SteeringModel make_steering(const SteeringConfig& s) {
  if (!s.steering_wheel_angles.empty()) return vehicle::SteeringModel(s.steering_wheel_angles, s.wheel_angles);
  return vehicle::SteeringModel(s.ratio);
}

// Replaces a non-finite output by 0 and marks the wheel's sample as out of range.
void sanitize(double& v, std::uint32_t& flags) noexcept {
  if (!finite(v)) {
    v = 0.0;
    flags |= bit(Flag::input_out_of_range);
  }
}

// One pass without branches first: x - x is 0 for every finite x and NaN otherwise (no
// -ffinite-math-only here), so the sum is 0 exactly when every output is finite.
void sanitize(WheelState& w) noexcept {
  double probe = 0.0;
#define TYREFRIC_X(name, unit, can_signal, doc) probe += w.name - w.name;
  TYREFRIC_WHEEL_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
  if (probe == 0.0) return;
#define TYREFRIC_X(name, unit, can_signal, doc) sanitize(w.name, w.flags);
  TYREFRIC_WHEEL_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
}

void sanitize(VehicleState& s) noexcept {
  double probe = 0.0;
#define TYREFRIC_X(name, unit, doc) probe += s.name - s.name;
  TYREFRIC_VEHICLE_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
  if (probe == 0.0) return;
#define TYREFRIC_X(name, unit, doc) sanitize(s.name, s.flags);
  TYREFRIC_VEHICLE_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
}

monitors::SuiteParameters monitor_parameters(const EstimatorConfig& c) {
  monitors::SuiteParameters p;
  p.vehicle = c.vehicle;
  p.tie_rod_newton_per_volt = c.tie_rod.newton_per_volt();
  p.tie_rod_output_range_v = c.tie_rod.amplifier_output_range_v;
  p.tie_rod_adc_bits = c.tie_rod.adc_bits;
  if (c.wheel_load.source == WheelLoadSource::arm_angle_table) {
    p.wheel_load_valid_min = c.wheel_load.valid_min;
    p.wheel_load_valid_max = c.wheel_load.valid_max;
  }
  p.rolling_radius = c.tyre.dynamic_rolling_radius;
  p.adhesion_min = c.estimator.adhesion_min;
  return p;
}

}  // namespace

const char* to_string(Signal s) noexcept {
  static constexpr const char* kNames[] = {
#define TYREFRIC_X(name, presence, unit, doc) #name,
      TYREFRIC_INPUT_SIGNALS(TYREFRIC_X)
#undef TYREFRIC_X
  };
  const auto i = static_cast<std::size_t>(s);
  return i < kSignalCount ? kNames[i] : "unknown";
}

FrictionEstimator::Wheel::Wheel(const EstimatorConfig& config, geometry::Side side)
    : kinematics(side == geometry::Side::left ? config.suspension_left : config.suspension_right, side, config.lever_arm,
                 config.estimator.vertical_load_moment),
      fusion(config.estimator.fusion),
      learner(config.estimator.trail_learner),
      moment_jump(config.estimator.fusion.moment_jump_sigmas, config.estimator.input_std.aligning_moment) {}

FrictionEstimator::FrictionEstimator(const EstimatorConfig& config)
    : config_(config),
      steering_(make_steering(config.steering)),
      contact_length_(make_contact_length(config)),
      inversion_(config),
      yaw_filter_(config.estimator.yaw_acceleration_cutoff_hz, config.estimator.signal_timeout_s),
      wheels_{{Wheel(config, geometry::Side::left), Wheel(config, geometry::Side::right)}},
      monitors_(config.estimator.monitors, monitor_parameters(config)),
      blocking_flags_(kBlockingFlags | (config.estimator.monitors.left_right.mu_split_blocks ? bit(Flag::mu_split) : 0u) |
                      (config.estimator.monitors.left_right.inconsistent_blocks ? bit(Flag::left_right_inconsistent) : 0u)),
      fault_flags_(kFaultFlags |
                   (config.estimator.monitors.left_right.inconsistent_blocks ? bit(Flag::left_right_inconsistent) : 0u)) {
  if (config.wheel_load.source == WheelLoadSource::arm_angle_table) {
    load_table_.emplace(config.wheel_load.arm_angles, config.wheel_load.loads, config.wheel_load.valid_min,
                        config.wheel_load.valid_max);
  }
}

void FrictionEstimator::reset() noexcept {
  yaw_filter_.reset();
  monitors_.reset();
  for (Wheel& w : wheels_) {
    w.fusion.reset();
    w.learner.reset();
    w.moment_jump.reset();
  }
  t_last_ = 0.0;
  started_ = false;
  trusted_[0] = trusted_[1] = false;
  fy_last_[0] = fy_last_[1] = 0.0;
}

FrictionState FrictionEstimator::step(const SensorSample& s) noexcept {
  const TuningConfig& tuning = config_.estimator;
  FrictionState out;
  std::uint32_t vflags = 0;

  // Time base: a gap longer than the timeout or a time stamp going backwards is stale.
  double dt = 0.0;
  const bool t_ok = finite(s.t);
  if (!t_ok) {
    vflags |= bit(Flag::input_out_of_range);
  } else if (started_) {
    dt = s.t - t_last_;
    if (!(dt >= 0.0)) {
      dt = 0.0;
      vflags |= bit(Flag::stale_input);
    } else if (dt > tuning.signal_timeout_s) {
      vflags |= bit(Flag::stale_input);
    }
  }
  out.t = t_ok ? s.t : t_last_;

  // Supervision hooks: explicit stale bits and signal ages.
  std::uint32_t stale = s.stale_signals;
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    if (!(s.age_s[i] <= tuning.signal_timeout_s)) stale |= 1u << i;  // NaN age counts as stale
  }
  if (stale & kCommonSignals) vflags |= bit(Flag::stale_input);

  for (double v : {s.steering_wheel_angle, s.ay, s.yaw_rate, s.vx_sensor, s.vy_sensor}) {
    if (!finite(v)) vflags |= bit(Flag::input_out_of_range);
  }

  // Vehicle quantities (docs/method.md 2).
  const vehicle::SteeringAngle steer = steering_.wheel_angle(s.steering_wheel_angle);
  if (steer.out_of_range) vflags |= bit(Flag::input_out_of_range);
  const double delta = steer.wheel_angle;
  const double r = or_zero(s.yaw_rate);
  const vehicle::PlanarVelocity v =
      vehicle::cg_velocity(or_zero(s.vx_sensor), or_zero(s.vy_sensor), r, config_.optical_sensor_position);
  const double rdot = (t_ok && finite(s.yaw_rate)) ? yaw_filter_.update(s.t, s.yaw_rate) : yaw_filter_.value();
  if (!(v.vx >= tuning.min_speed)) vflags |= bit(Flag::low_speed);
  const vehicle::SlipAngles slip = vehicle::slip_angles(config_.vehicle, v.vx, v.vy, r, delta);
  const vehicle::AxleLateralForces axle = vehicle::axle_lateral_forces(config_.vehicle, or_zero(s.ay), rdot, delta);

  // Wheel loads: the arm-angle table or the load-transfer model.
  std::array<double, 2> arm = {s.arm_angle_fl, s.arm_angle_fr};
  std::array<std::uint32_t, 2> wflags = {vflags, vflags};
  std::array<double, 2> fz{};
  const std::array<Signal, 2> arm_signal = {Signal::arm_angle_fl, Signal::arm_angle_fr};
  const std::array<Signal, 2> rod_signal = {Signal::tie_rod_force_fl, Signal::tie_rod_force_fr};
  const std::array<double, 2> rod_force = {s.tie_rod_force_fl, s.tie_rod_force_fr};
  bool any_load_bad = false;
  for (std::size_t i = 0; i < 2; ++i) {
    if (!finite(arm[i]) || arm[i] < config_.arm_angle.range_min || arm[i] > config_.arm_angle.range_max) {
      wflags[i] |= bit(Flag::input_out_of_range);
      arm[i] = finite(arm[i]) ? arm[i] : 0.0;
    }
    if (stale & (signal_bit(arm_signal[i]) | signal_bit(rod_signal[i]))) wflags[i] |= bit(Flag::stale_input);
    if (!finite(rod_force[i]) || std::fabs(rod_force[i]) > config_.tie_rod.force_range()) {
      wflags[i] |= bit(Flag::input_out_of_range);
    }
  }
  if (load_table_) {
    for (std::size_t i = 0; i < 2; ++i) {
      const vehicle::WheelLoad load = load_table_->load(arm[i]);
      fz[i] = load.fz;
      if (load.out_of_range || !finite(s.arm_angle_fl + s.arm_angle_fr)) any_load_bad = true;
    }
    // Each wheel's lateral force depends on both loads (split by load), and so on both arm angles.
    if (stale & (signal_bit(Signal::arm_angle_fl) | signal_bit(Signal::arm_angle_fr))) {
      wflags[0] |= bit(Flag::stale_input);
      wflags[1] |= bit(Flag::stale_input);
    }
  } else {
    const vehicle::FrontWheelLoads loads = vehicle::load_transfer_wheel_loads(config_.vehicle, or_zero(s.ay));
    fz = {loads.left, loads.right};
    any_load_bad = !(fz[0] > 0.0 && fz[1] > 0.0);
  }
  if (any_load_bad) {
    wflags[0] |= bit(Flag::wheel_load_out_of_range);
    wflags[1] |= bit(Flag::wheel_load_out_of_range);
  }
  // Per-wheel slip angles, and the axle force shared by them (docs/method.md 2) or by load (thesis 6.6).
  // Each wheel's own steer angle: toe and compliance steer, the latter from the last sample's
  // split (one sample of lag, far below the tyre's own relaxation).
  const vehicle::WheelSteerAngles wheel_steer =
      vehicle::wheel_steer_angles(delta, config_.steering.alignment, fy_last_[0], fy_last_[1]);
  const vehicle::FrontWheelSlipAngles wheel_slip =
      vehicle::front_wheel_slip_angles(config_.vehicle, v.vx, v.vy, r, wheel_steer.left, wheel_steer.right);
  slip_wheel_[0] = wheel_slip.valid ? wheel_slip.left : 0.0;
  slip_wheel_[1] = wheel_slip.valid ? wheel_slip.right : 0.0;
  vehicle::WheelLateralForces fy = vehicle::split_by_load(axle.front, fz[0], fz[1]);
  share_[0] = (fz[0] > 0.0 && fz[1] > 0.0) ? fz[0] / (fz[0] + fz[1]) : 0.5;
  const tyre::TyreCharacteristic& force_law = inversion_.characteristic();
  if (tuning.lateral_force_split == LateralForceSplitMode::slip_angle && wheel_slip.valid &&
      (force_law.has_force_curve() || config_.tyre.cornering_stiffness)) {
    vehicle::WheelForceModelInput in[2];
    for (std::size_t i = 0; i < 2; ++i) {
      in[i].slip_angle = slip_wheel_[i];
      in[i].fz = fz[i];
      // A wheel's own friction estimate shapes its predicted saturation only while it is valid
      // (known to its sigma limit). Otherwise the prior stands in: feeding an uncertain estimate back
      // into its own share would let a low estimate lower its force and so itself (a loop that drifts).
      const double mu_own = std::fmin(std::fmax(wheels_[i].fusion.mean(), 0.1), tuning.mu_max);
      in[i].mu = trusted_[i] ? mu_own : tuning.fusion.initial_mu;
      if (config_.tyre.cornering_stiffness) {
        const tyre::LoadCurve& c = *config_.tyre.cornering_stiffness;
        in[i].cornering_stiffness = tyrefric::detail::interpolate(c.fz, c.values, fz[i]).value;
      }
    }
    // The table's own force curve where it has one (the tyre's Fy(alpha) shape near saturation),
    // else the brush force law with C(Fz) (docs/method.md 2). The table is the left tyre's; the
    // right one is its mirror image, F_right(alpha) = -F_left(-alpha) (as in the inversion below).
    const vehicle::LateralForceSplit split =
        force_law.has_force_curve()
            ? vehicle::split_by_predicted_forces(axle.front, force_law.lateral_force(in[0].slip_angle, in[0].fz, in[0].mu),
                                                 -force_law.lateral_force(-in[1].slip_angle, in[1].fz, in[1].mu),
                                                 in[0].mu * in[0].fz, in[1].mu * in[1].fz, in[0].fz, in[1].fz)
            : vehicle::split_by_slip_angle(axle.front, in[0], in[1]);
    fy = split.forces;
    share_[0] = split.left_share;
  }
  share_[1] = 1.0 - share_[0];
  fy_last_[0] = fy.left;
  fy_last_[1] = fy.right;

  // Plausibility monitors on the raw signals (estimator/monitors/): their flags block the
  // affected wheels, and the tie-rod forces come back with a tracked offset removed.
  monitors::SuiteInputs mi;
  mi.t = t_ok ? s.t : t_last_;
  mi.dt = dt;
  mi.steering_wheel_angle = s.steering_wheel_angle;
  mi.ay = s.ay;
  mi.yaw_rate = s.yaw_rate;
  mi.vx_sensor = s.vx_sensor;
  mi.vy_sensor = s.vy_sensor;
  mi.tie_rod_force = rod_force;
  mi.arm_angle = {s.arm_angle_fl, s.arm_angle_fr};
  mi.wheel_load = fz;
  mi.wheel_speed = {s.wheel_speed_fl, s.wheel_speed_fr};
  mi.drive_torque = s.drive_torque;
  mi.vx = v.vx;
  mi.vy = v.vy;
  const monitors::SuiteResult mon = monitors_.before_inversion(mi);
  vflags |= mon.vehicle_flags;

  slip_front_ = slip.front;
  delta_ = delta;
  WheelStage stage[2] = {
      invert_wheel(wheels_[0], mon.tie_rod_force[0], arm[0], fz[0], fy.left, wflags[0] | mon.wheel_flags[0]),
      invert_wheel(wheels_[1], mon.tie_rod_force[1], arm[1], fz[1], fy.right, wflags[1] | mon.wheel_flags[1])};
  // Left/right consistency sees each wheel's sample as valid if nothing but its own verdict could block it.
  monitors::WheelFrictionSample lr[2];
  for (int i = 0; i < 2; ++i) {
    const WheelInversionResult& inv = stage[i].inversion;
    lr[i].valid = inv.observable && (stage[i].flags & blocking_flags_) == 0 &&
                  inv.mu_potential_std <= config_.estimator.monitors.left_right.max_sample_std;
    lr[i].mu_potential = inv.mu_potential;
    lr[i].fy = i == 0 ? fy.left : fy.right;
    lr[i].mz = stage[i].moments.tyre;
    lr[i].fz = fz[i];
    lr[i].half_length = stage[i].half_length;
    lr[i].adhesion_fraction = inv.adhesion_fraction;
  }
  const std::uint32_t lr_flags = monitors_.after_inversion(dt, lr[0], lr[1], axle.front, slip.front);
  stage[0].flags |= lr_flags;
  stage[1].flags |= lr_flags;
  fuse_wheel(wheels_[0], stage[0], fz[0], fy.left, dt, out.fl);
  fuse_wheel(wheels_[1], stage[1], fz[1], fy.right, dt, out.fr);

  VehicleState& vs = out.vehicle;
  vs.steering_angle = delta;
  vs.vx = v.vx;
  vs.vy = v.vy;
  vs.sideslip_angle = slip.sideslip;
  vs.slip_angle_front = slip.front;
  vs.slip_angle_rear = slip.rear;
  vs.fy_front = axle.front;
  vs.fy_rear = axle.rear;
  vs.yaw_acceleration = rdot;
  vs.flags = vflags;
  sanitize(vs);

  if (t_ok) {
    t_last_ = s.t;
    started_ = true;
  }
  return out;
}

FrictionEstimator::WheelStage FrictionEstimator::invert_wheel(Wheel& w, double tie_rod_force, double arm_angle,
                                                              double fz, double fy, std::uint32_t flags) noexcept {
  const geometry::CornerMoments m =
      w.kinematics.from_tie_rod_force(or_zero(tie_rod_force), fy, fz, delta_, arm_angle);  // docs/method.md 3
  if (!m.valid) flags |= bit(Flag::input_out_of_range);

  // Half contact length: the learned t0 where a load bin is trained, else the configured source.
  const tyre::HalfLength configured = contact_length_.half_length(fz);
  double a = configured.value;
  if (configured.extrapolated) flags |= bit(Flag::half_length_extrapolated);
  const double learned_t0 = w.learner.enabled() ? w.learner.zero_slip_trail(fz) : 0.0;
  if (learned_t0 > 0.0) {
    a = 3.0 * learned_t0;  // docs/method.md 4: a_eff = 3 t0
    flags |= bit(Flag::half_length_learned);
  }

  WheelStage stage;
  stage.moments = m;
  // A calibrated table describes the tyre mounted on the left; the right tyre is its mirror
  // image (TYRESIDE), T_right(u; sign) = T_left(u; -sign), so the right wheel reads it mirrored.
  // The brush is symmetric, so this changes nothing there.
  stage.mirror = w.kinematics.axis().side() == geometry::Side::right ? -1.0 : 1.0;
  stage.inversion = inversion_.invert(stage.mirror * fy, stage.mirror * m.tyre, fz, a);  // docs/method.md 6
  stage.half_length = a;
  stage.learned_t0 = learned_t0;
  stage.flags = flags | stage.inversion.flags;
  return stage;
}

void FrictionEstimator::fuse_wheel(Wheel& w, WheelStage& stage, double fz, double fy, double dt,
                                   WheelState& out) noexcept {
  const geometry::CornerMoments& m = stage.moments;
  const WheelInversionResult& inv = stage.inversion;
  std::uint32_t flags = stage.flags;
  const double a = stage.half_length;
  const bool observable = inv.observable && (flags & blocking_flags_) == 0;

  // The t0 learner must not learn from a faulty sensor either.
  constexpr std::uint32_t kLearnerBlocking = bit(Flag::low_speed) | bit(Flag::stale_input) |
                                             bit(Flag::input_out_of_range) | bit(Flag::wheel_load_out_of_range) |
                                             bit(Flag::inconsistent_sign) | kFaultFlags;
  if (w.learner.enabled()) {
    // Near-linear means the inversion itself sees (almost) full adhesion: a sample that already
    // shows partial sliding is not used, whatever the friction level (this breaks the circle of
    // learning t0 with a wrong mu reference on a low-mu surface).
    const bool near_linear = (inv.flags & (bit(Flag::insufficient_excitation) |
                                           bit(Flag::trail_above_adhesion_limit))) != 0;
    const bool eligible = (flags & kLearnerBlocking) == 0 && near_linear;
    w.learner.offer(dt, fz, fy, eligible ? inv.trail : -1.0, slip_front_, inv.mu_used, w.fusion.mean());
  }

  // A per-sample value beyond the physically possible is no measurement (docs/method.md 6).
  const bool plausible = inv.mu_potential <= config_.estimator.mu_max + 3.0 * inv.mu_potential_std;
  // The trail-residual check against the estimate before this sample (docs/method.md 6): also on
  // samples whose trail is too long to invert, which say the most against a low estimate.
  constexpr std::uint32_t kTrailRegimes = bit(Flag::insufficient_excitation) | bit(Flag::trail_above_adhesion_limit);
  FusionOutcome trail_check = FusionOutcome::predicted_only;
  TrailResidual r;
  if ((flags & blocking_flags_ & ~kTrailRegimes) == 0 && m.valid) {
    r = inversion_.trail_residual(stage.mirror * fy, stage.mirror * m.tyre, fz, a, w.fusion.mean(), w.fusion.std(),
                                  inv);
    if (r.valid) trail_check = w.fusion.check_trail(dt, r.normalised, r.residual);
  }
  // A sample whose upper end is unbounded says only "at least": no value for the fusion.
  bool value = observable && plausible && inv.upper_bounded;
  double sample_std = inv.mu_potential_std, model_std = inv.mu_potential_model_std;
  double sample_mu = inv.mu_potential;
  // A sample that gives no value still says where its trail lies: its residual against the
  // estimate, linearised there, is a measurement of mu whose sigma is read at the estimate, not at
  // the sample's own noisy point. Dropping these samples left the fusion the low tail, a value
  // biased low (docs/method.md 6, "Lower bounds as measurements"). Not at full sliding, where the
  // trail falls too steeply for a linearisation, and not before there is an estimate to read at.
  bool linearised = false;
  if (!value && config_.estimator.fusion.linearise_lower_bounds && plausible && r.valid && r.sensitivity < 0.0 &&
      w.fusion.updates() > 0 && (flags & bit(Flag::full_sliding)) == 0) {
    const double slope = -r.sensitivity;
    value = linearised = true;
    sample_mu = w.fusion.mean() + r.residual / slope;
    sample_std = r.sample_std / slope;
    model_std = std::fmin(sample_std, r.model_std / slope);
  }
  // Nor one that is bounded only thanks to its own noise: read where the samples lie (their mean
  // trail at this Fy and Fz), an error they all share may make it no sliding at all. Then the
  // estimate is not bounded at this excitation and is unknown; otherwise that distance is its
  // model sigma here (docs/method.md 6, "The estimate's upper end"). A linearised sample has no value
  // of its own that its noise could have bounded.
  bool estimate_unbounded = false;
  if (value && !linearised && r.valid && w.fusion.has_trail_offset() && config_.estimator.model_upper_bound_sigmas > 0.0) {
    const EstimateUpperEnd e =
        inversion_.estimate_upper_end(stage.mirror * fy, fz, a, r.predicted + w.fusion.trail_offset());
    if (!e.bounded) {
      value = false;
      estimate_unbounded = true;
      flags |= bit(Flag::insufficient_excitation);
    } else {
      model_std = std::fmax(model_std, e.std);
      sample_std = std::fmax(sample_std, model_std);
    }
  }
  const FusionOutcome outcome = w.fusion.step(dt, value, sample_mu, sample_std, model_std);
  // Bounds (docs/method.md 6): mu >= mu_used, so mu_used - k sigma is a lower bound from this sample
  // alone; the fused estimate is lifted to it. Only from a sample the monitors trust.
  constexpr std::uint32_t kBoundBlocking = bit(Flag::low_speed) | bit(Flag::stale_input) |
                                           bit(Flag::input_out_of_range) | bit(Flag::inconsistent_sign) | kFaultFlags;
  double lower = 0.0;
  if ((flags & (kBoundBlocking | fault_flags_)) == 0) {
    lower = std::fmax(0.0, inv.mu_used - config_.estimator.lower_bound_sigmas * inv.mu_used_std);
    w.fusion.raise_to(std::fmin(lower, config_.estimator.mu_max));
  }
  // A contradiction stays until a later sample sets a level: waiting for the held value's sigma
  // to grow kept it valid after a change (docs/method.md 6, "Trail residual").
  const bool contradicted = w.fusion.contradicted();
  const bool updated = outcome == FusionOutcome::accepted || outcome == FusionOutcome::reacquired ||
                       outcome == FusionOutcome::reopened;
  if (outcome == FusionOutcome::rejected || contradicted) flags |= bit(Flag::outlier_rejected);
  if (outcome == FusionOutcome::reacquired) flags |= bit(Flag::fusion_reacquired);
  if (outcome == FusionOutcome::reopened || trail_check == FusionOutcome::reopened) flags |= bit(Flag::surface_change);
  if (updated) {
    flags |= bit(Flag::measurement_accepted);
  }
  // Degrade to "unknown" rather than report a held number as valid: while a fault is active, once
  // the held estimate's sigma has grown beyond the configured limit, or while this wheel's samples
  // are being gated out (a change or a fault: either way the held value is in doubt).
  // And not before min_updates samples have been taken since the estimate (re)started: a few
  // samples (often a noise-made full-sliding one at the start) must not make it valid.
  if ((flags & fault_flags_) != 0 || outcome == FusionOutcome::rejected || contradicted || estimate_unbounded ||
      w.fusion.updates() < config_.estimator.fusion.min_updates ||
      !(w.fusion.std() <= config_.estimator.monitors.max_valid_std) ||
      !(w.fusion.mean() <= config_.estimator.mu_max)) {
    flags |= bit(Flag::estimate_invalid);
  }

  out.fz = fz;
  out.fy = fy;
  out.mz_total = m.total;
  out.mz_caster = m.caster;
  out.mz_vertical = m.vertical;
  out.mz_pneumatic = m.pneumatic;
  out.mz_tyre = m.tyre;
  out.half_contact_length = a;
  out.trail = inv.trail;
  out.adhesion_fraction = inv.adhesion_fraction;
  out.transition_point = inv.transition_point;
  out.mu_used = inv.mu_used;
  out.mu_potential_mz = inv.mu_potential_mz;
  out.mu_potential_fy = inv.mu_potential_fy;
  out.mu_potential_sample_std = inv.mu_potential_std;
  out.mu_potential = w.fusion.mean();
  out.mu_potential_std = w.fusion.std();
  out.time_since_update = w.fusion.time_since_update();
  out.mu_available = out.mu_potential - inv.mu_used;  // docs/method.md 6 step 4
  out.caster = m.caster_angle;
  out.kingpin = m.kingpin_angle;
  out.tie_rod_lever_arm = m.lever_arm;
  out.zero_slip_trail_learned = stage.learned_t0;
  out.mu_potential_lower = lower;
  const std::size_t index = &w == &wheels_[0] ? 0 : 1;
  trusted_[index] = (flags & bit(Flag::estimate_invalid)) == 0;
  // A moment jump (docs/method.md 6, "A surface step"): the held estimate is the surface's behind
  // the wheel, so it is not printed as valid on this sample. Only the published validity: the split
  // keeps reading the estimate it trusted (trusted_ above), so a jump changes no force or estimate.
  if (w.moment_jump.update(m.valid ? m.tyre : std::numeric_limits<double>::quiet_NaN())) {
    flags |= bit(Flag::estimate_invalid) | bit(Flag::moment_jump);
  }
  out.slip_angle = slip_wheel_[index];
  out.lateral_force_share = share_[index];
  out.flags = flags;
  sanitize(out);
}

}  // namespace tyrefric::estimator
