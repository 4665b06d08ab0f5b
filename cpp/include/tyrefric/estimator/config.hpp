#pragma once
// The validated configuration of the friction estimator: one TOML file (the schema is in
// docs/config.md; the bundled reference car is python/tyrefric/data/golf_mk5_variant.toml),
// read by C++ with toml++ and by Python through the same loader, so there is one validation
// and one set of error messages ("key.path: expected X, got Y"; unknown keys are errors).
// Everything here is SI (the file's _deg/_kg keys are converted on reading).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tyrefric/config/config_error.hpp"
#include "tyrefric/estimator/monitors/monitors_config.hpp"
#include "tyrefric/geometry/corner_moments.hpp"
#include "tyrefric/geometry/lever_arm_table.hpp"
#include "tyrefric/geometry/steering_axis.hpp"
#include "tyrefric/tyre/characteristic.hpp"
#include "tyrefric/tyre/contact_length.hpp"
#include "tyrefric/vehicle/bicycle_model.hpp"
#include "tyrefric/vehicle/steering.hpp"

namespace tyrefric::estimator {

struct SteeringConfig {
  double ratio = 0.0;                          // i_s [-]; 0 when the table is used
  std::vector<double> steering_wheel_angles;   // table [rad] (empty: constant ratio)
  std::vector<double> wheel_angles;            // table [rad]
  vehicle::WheelAlignment alignment;           // toe_in_rad, compliance_steer_rad_per_n (0: delta for both wheels)
};

// [tyre.characteristic] kind: the thesis' closed-form brush, or a calibrated table
// T(u; Fz[, mu]) (docs/characteristic.md; written by `tyrefric calibrate characteristic`).
enum class CharacteristicKind { brush, table };

struct TyreConfig {
  std::string name;                            // free text
  double dynamic_rolling_radius = 0.0;         // r_dyn [m]
  tyre::HalfLengthSource half_length_source = tyre::HalfLengthSource::footprint;
  tyre::LoadCurve footprint;                   // half length a(Fz) [m]
  std::optional<tyre::LoadCurve> zero_slip_trail;  // t0(Fz) [m], for effective_trail
  // C(Fz) [N/rad]: [tyre.cornering_stiffness], required for estimator.lateral_force_split =
  // "slip_angle" (vehicle/lateral_force_split.hpp); written by `tyrefric calibrate characteristic`.
  std::optional<tyre::LoadCurve> cornering_stiffness;
  CharacteristicKind characteristic = CharacteristicKind::brush;
  // kind = "table" only: where the table came from (free text) and the table itself, already
  // validated by tyre::TyreCharacteristic::table() with required loads = the wheel-load sensor's
  // valid range (sensors.wheel_load.valid_kg).
  std::string characteristic_provenance;
  tyre::CharacteristicTableData characteristic_table;
};

// The characteristic the per-wheel inversion uses (brush, or the configured table).
tyre::TyreCharacteristic make_characteristic(const TyreConfig& tyre);

struct TieRodSensorConfig {
  double load_washer_sensitivity_pc_per_n = 0.0;  // [pC/N]
  double amplifier_scale_pc_per_v = 0.0;          // [pC/V]
  double amplifier_output_range_v = 0.0;          // +/- [V]
  int adc_bits = 16;                              // signed input
  double newton_per_volt() const noexcept { return amplifier_scale_pc_per_v / load_washer_sensitivity_pc_per_n; }
  double force_range() const noexcept { return newton_per_volt() * amplifier_output_range_v; }  // [N]
};

struct ArmAngleSensorConfig {
  double differential_sensitivity_v_per_deg = 0.0;  // (U1 - U2) per degree [V/deg]
  double zero_offset_v = 0.0;                       // U1 - U2 at zero angle [V]
  double range_min = 0.0, range_max = 0.0;          // linear range [rad]
};

enum class WheelLoadSource { arm_angle_table, load_transfer_model };

struct WheelLoadConfig {
  WheelLoadSource source = WheelLoadSource::arm_angle_table;
  std::vector<double> arm_angles;     // [rad]
  std::vector<double> loads;          // [N]
  double valid_min = 0.0, valid_max = 0.0;  // [N]
};

struct InputStd {
  double lateral_force = 0.0;   // sigma_Fy [N]
  double aligning_moment = 0.0; // sigma_Mz [N m]
  double wheel_load = 0.0;      // sigma_Fz [N]
  double half_length = 0.0;     // sigma_a [m]
};

struct FusionConfig {
  double initial_mu = 1.0;
  double initial_std = 0.5;
  double process_noise_per_sqrt_s = 0.3;  // random-walk sigma growth [1/sqrt(s)]
  double outlier_gate_sigma = 4.0;        // innovations beyond this many sigma are rejected
  double follow_time_s = 1.0;             // a persistent surface change is followed within this time [s]
  double min_std = 0.0;                   // floor of the reported/used sigma [-]
  // Change detector (two-sided CUSUM on the normalised innovations, docs/method.md 6): each
  // sample adds z - drift; beyond the threshold the estimate re-opens. threshold 0: off.
  double change_drift_sigma = 0.5;        // [sigma]
  double change_threshold_sigma = 0.0;    // [sigma]
  // A sample whose trail lies further than this from the trail the estimate predicts for it, or
  // whose trail-residual CUSUM is above it, contradicts the estimate: it is "unknown" on that
  // sample (docs/method.md 6). 0: off.
  double trail_contradiction_sigma = 0.0;  // [sigma]
  // An estimate is reported valid only after this many samples have been taken since it
  // (re)started (reset, reacquisition, re-opening): a few samples are not an average [-].
  int min_updates = 0;
  // A sample that gives no value (its trail too long to invert, or its upper end unbounded) enters
  // as its trail residual linearised at the estimate, instead of being dropped: dropping them leaves
  // the fusion the low tail of the samples (docs/method.md 6, "Lower bounds as measurements").
  bool linearise_lower_bounds = false;
  // A tyre moment this many sigma of its noise from the mean of the wheel's last few samples: the
  // surface is changing under the wheel, and the held estimate is not valid on that sample
  // (docs/method.md 6, "A surface step"; estimator/moment_jump.hpp). 0: off.
  double moment_jump_sigmas = 0.0;  // [sigma]
};

struct TrailLearnerConfig {
  bool enabled = false;
  std::vector<double> fz_bin_edges;   // [N], strictly increasing
  double min_lateral_force = 0.0;     // [N]
  double max_mu_used = 0.0;           // near-linear range: |Fy|/Fz below this [-]
  double max_slip_angle = 0.0;        // |alpha_F| below this [rad]
  double min_samples = 0.0;           // effective samples before a bin is used [-]
  double forgetting_time_s = 0.0;     // exponential forgetting [s]
  double trail_min = 0.0, trail_max = 0.0;  // accepted t0 [m]
};

// How the front axle's lateral force is shared between the wheels (docs/method.md 2).
enum class LateralForceSplitMode { load, slip_angle };

// Model errors added to the per-sample sigma (docs/method.md 6, "Honest sigma"): the parts of
// the error that do not shrink with averaging and that the sensor noise does not cover.
struct ModelErrorConfig {
  double lateral_force_relative = 0.0;  // per-wheel Fy (the axle split) [-, of |Fy|]
  double trail_relative = 0.0;          // the characteristic's trail (calibration, wear) [-, of |Mz|]
  double aligning_moment = 0.0;         // moments the corner model leaves out (rolling resistance, drive force) [N m]
  // The piezo chain's reset state: the tyre's straight-ahead forces on a surface of unknown
  // friction (calibrate characteristic writes it); counts only with relative_to_reset [N m].
  double reset_moment = 0.0;
};

struct TuningConfig {
  double min_speed = 5.0;               // [m/s]
  double adhesion_min = 0.05;           // lambda below: full sliding
  double adhesion_max = 0.95;           // lambda above: not observable
  double min_mu_used = 0.05;            // [-]
  double min_lateral_force = 200.0;     // [N]
  double yaw_acceleration_cutoff_hz = 5.0;
  double signal_timeout_s = 0.1;        // [s]
  // The Fz "jacking" moment about the steering axis as the tie-rod chain sees it (beyond the
  // thesis): reset_arm_angle follows from reset_load through the wheel-load table (0 without one).
  geometry::VerticalLoadMomentModel vertical_load_moment;
  LateralForceSplitMode lateral_force_split = LateralForceSplitMode::load;
  double mu_max = 1.6;                  // a fused value above this is physically impossible: never valid [-]
  double lower_bound_sigmas = 5.0;      // mu_potential_lower = mu_used - k sigma(mu_used) [-] (docs/method.md 6, "Bounds")
  // A sample is a value only if a trail this many sigma_Mz longer still gives a finite mu; else a
  // lower bound only (docs/method.md 6, "The upper end of a sample's interval") [-].
  double upper_bound_sigmas = 1.75;
  // The fused estimate is a value only while its samples' mean trail, this many model-error
  // sigma_Mz longer, still gives a finite mu; its sigma is at least the distance over k
  // (docs/method.md 6, "The estimate's upper end") [-]. 0 turns the check off.
  double model_upper_bound_sigmas = 1.25;
  InputStd input_std;
  ModelErrorConfig model_error;
  FusionConfig fusion;
  TrailLearnerConfig trail_learner;
  monitors::MonitorsConfig monitors;    // [estimator.monitors] plausibility monitors (docs/monitors.md)
};

struct EstimatorConfig {
  std::string source;                         // file path or name, for messages
  int schema_version = 1;
  vehicle::VehicleParameters vehicle;
  SteeringConfig steering;
  geometry::SuspensionHardPoints suspension_left;
  geometry::SuspensionHardPoints suspension_right;  // mirror of the left unless given
  bool suspension_right_given = false;
  std::optional<geometry::LeverArmTable> lever_arm;  // [tie_rod_lever_arm], left wheel
  TyreConfig tyre;
  Eigen::Vector2d optical_sensor_position = Eigen::Vector2d::Zero();  // (x_s, y_s) from the CG [m]
  TieRodSensorConfig tie_rod;
  ArmAngleSensorConfig arm_angle;
  WheelLoadConfig wheel_load;
  TuningConfig estimator;
  // The TOML text this was validated from (what a copy in another process re-validates:
  // pickling from Python).
  std::string document;
};

// Reads and validates a configuration file; throws ConfigError naming the key path.
// The [can] section (where each input comes from on the buses) belongs to the pipeline and is
// not read here: pipeline::load_config (pipeline/config.hpp) validates the whole file.
EstimatorConfig load_config(const std::string& path);
// The same from TOML text (`source_name` appears in syntax errors).
EstimatorConfig load_config_string(std::string_view text, std::string_view source_name = "<string>");
// The bundled reference car as installed with the C++ package (share/tyrefric/).
std::string installed_default_config_path();

}  // namespace tyrefric::estimator
