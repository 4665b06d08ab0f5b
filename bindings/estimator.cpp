// Python bindings of the estimator area: the validated configuration, FrictionEstimator with
// per-sample step (dict in, dict out) and a batch run over NumPy columns (loop in C++, GIL
// released), the flag names, and ConfigError as a ValueError subclass carrying key_path.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <array>
#include <sstream>
#include <string>
#include <vector>

#include "bind.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

namespace py = pybind11;
using Eigen::Index;
using Eigen::VectorXd;
using RowsIn = Eigen::Ref<const VectorXd>;

namespace tyrefric::bindings {
namespace {
using namespace tyrefric::estimator;

constexpr const char* kRequiredInputs[] = {"t", "steering_wheel_angle", "ay", "yaw_rate", "vx_sensor", "vy_sensor",
                                           "tie_rod_force_fl", "tie_rod_force_fr", "arm_angle_fl", "arm_angle_fr"};
constexpr const char* kOptionalInputs[] = {"wheel_speed_fl", "wheel_speed_fr", "wheel_speed_rl", "wheel_speed_rr",
                                            "drive_torque"};
constexpr std::size_t kOptionalCount = sizeof(kOptionalInputs) / sizeof(kOptionalInputs[0]);
constexpr std::size_t kInputCount = 10 + kOptionalCount;

// Every output column: name and how to read it from a FrictionState. One table for step and run.
struct Column {
  std::string name;
  double (*get)(const FrictionState&);
};

#define TYREFRIC_WHEEL_COLUMN(field)                                                     \
  Column{#field "_fl", [](const FrictionState& s) { return static_cast<double>(s.fl.field); }}, \
      Column{#field "_fr", [](const FrictionState& s) { return static_cast<double>(s.fr.field); }}
#define TYREFRIC_VEHICLE_COLUMN(field) \
  Column{#field, [](const FrictionState& s) { return static_cast<double>(s.vehicle.field); }}

const std::vector<Column>& float_columns() {
  static const std::vector<Column> columns = {
      Column{"t", [](const FrictionState& s) { return s.t; }},
      TYREFRIC_WHEEL_COLUMN(mu_potential), TYREFRIC_WHEEL_COLUMN(mu_potential_std),
      TYREFRIC_WHEEL_COLUMN(mu_potential_mz), TYREFRIC_WHEEL_COLUMN(mu_potential_fy),
      TYREFRIC_WHEEL_COLUMN(mu_potential_sample_std), TYREFRIC_WHEEL_COLUMN(time_since_update),
      TYREFRIC_WHEEL_COLUMN(mu_used), TYREFRIC_WHEEL_COLUMN(mu_available),
      Column{"adhesion_fraction_fl", [](const FrictionState& s) { return s.fl.adhesion_fraction; }},
      Column{"adhesion_fraction_fr", [](const FrictionState& s) { return s.fr.adhesion_fraction; }},
      TYREFRIC_WHEEL_COLUMN(transition_point), TYREFRIC_WHEEL_COLUMN(trail),
      TYREFRIC_WHEEL_COLUMN(half_contact_length), TYREFRIC_WHEEL_COLUMN(fz), TYREFRIC_WHEEL_COLUMN(fy),
      TYREFRIC_WHEEL_COLUMN(mz_total), TYREFRIC_WHEEL_COLUMN(mz_caster), TYREFRIC_WHEEL_COLUMN(mz_vertical),
      TYREFRIC_WHEEL_COLUMN(mz_pneumatic), TYREFRIC_WHEEL_COLUMN(mz_tyre), TYREFRIC_WHEEL_COLUMN(caster),
      TYREFRIC_WHEEL_COLUMN(kingpin), TYREFRIC_WHEEL_COLUMN(tie_rod_lever_arm),
      TYREFRIC_WHEEL_COLUMN(zero_slip_trail_learned),
      TYREFRIC_VEHICLE_COLUMN(steering_angle), TYREFRIC_VEHICLE_COLUMN(vx), TYREFRIC_VEHICLE_COLUMN(vy),
      TYREFRIC_VEHICLE_COLUMN(sideslip_angle), TYREFRIC_VEHICLE_COLUMN(slip_angle_front),
      TYREFRIC_VEHICLE_COLUMN(slip_angle_rear), TYREFRIC_VEHICLE_COLUMN(fy_front), TYREFRIC_VEHICLE_COLUMN(fy_rear),
      TYREFRIC_VEHICLE_COLUMN(yaw_acceleration),
  };
  return columns;
}
#undef TYREFRIC_WHEEL_COLUMN
#undef TYREFRIC_VEHICLE_COLUMN

std::vector<std::string> output_columns() {
  std::vector<std::string> names;
  for (const auto& c : float_columns()) names.push_back(c.name);
  names.insert(names.end(), {"flags_fl", "flags_fr", "vehicle_flags"});
  return names;
}

double* input_slot(SensorSample& s, std::size_t i) {
  double* slots[] = {&s.t, &s.steering_wheel_angle, &s.ay, &s.yaw_rate, &s.vx_sensor, &s.vy_sensor,
                     &s.tie_rod_force_fl, &s.tie_rod_force_fr, &s.arm_angle_fl, &s.arm_angle_fr,
                     &s.wheel_speed_fl, &s.wheel_speed_fr, &s.wheel_speed_rl, &s.wheel_speed_rr, &s.drive_torque};
  return slots[i];
}

std::string known_keys_message() {
  std::string out;
  for (const char* k : kRequiredInputs) out += std::string(out.empty() ? "" : ", ") + k;
  for (const char* k : kOptionalInputs) out += std::string(", ") + k + " (optional)";
  return out + ", stale_signals (optional), age_s (optional)";
}

SensorSample sample_from_dict(const py::dict& d) {
  SensorSample s;
  std::size_t used = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    if (!d.contains(kRequiredInputs[i])) {
      throw py::key_error(std::string("missing input '") + kRequiredInputs[i] + "'; expected " + known_keys_message());
    }
    *input_slot(s, i) = py::cast<double>(d[kRequiredInputs[i]]);
    ++used;
  }
  for (std::size_t i = 0; i < kOptionalCount; ++i) {
    if (d.contains(kOptionalInputs[i])) {
      *input_slot(s, 10 + i) = py::cast<double>(d[kOptionalInputs[i]]);
      ++used;
    }
  }
  if (d.contains("stale_signals")) {
    s.stale_signals = py::cast<std::uint32_t>(d["stale_signals"]);
    ++used;
  }
  if (d.contains("age_s")) {
    const auto ages = py::cast<std::vector<double>>(d["age_s"]);
    if (ages.size() != kSignalCount) {
      throw std::invalid_argument("age_s: expected " + std::to_string(kSignalCount) + " ages, got " +
                                  std::to_string(ages.size()));
    }
    std::copy(ages.begin(), ages.end(), s.age_s.begin());
    ++used;
  }
  if (used != d.size()) {
    for (auto item : d) {
      const std::string key = py::cast<std::string>(item.first);
      bool known = key == "stale_signals" || key == "age_s";
      for (const char* k : kRequiredInputs) known = known || key == k;
      for (const char* k : kOptionalInputs) known = known || key == k;
      if (!known) throw py::key_error("unknown input '" + key + "'; expected " + known_keys_message());
    }
  }
  return s;
}

py::dict state_to_dict(const FrictionState& st) {
  py::dict out;
  for (const auto& c : float_columns()) out[py::str(c.name)] = c.get(st);
  out["flags_fl"] = st.fl.flags;
  out["flags_fr"] = st.fr.flags;
  out["vehicle_flags"] = st.vehicle.flags;
  return out;
}

using FlagVector = Eigen::Matrix<std::uint32_t, Eigen::Dynamic, 1>;

py::dict run_columns(FrictionEstimator& est, const py::dict& columns) {
  Index n = -1;
  // Columns are copied once into Eigen vectors (float64); the loop then reads raw pointers.
  std::vector<VectorXd> owned;
  owned.reserve(kInputCount);
  std::vector<const double*> data(kInputCount, nullptr);
  for (std::size_t i = 0; i < 10; ++i) {
    if (!columns.contains(kRequiredInputs[i])) {
      throw py::key_error(std::string("missing input column '") + kRequiredInputs[i] + "'");
    }
    owned.push_back(py::cast<VectorXd>(columns[kRequiredInputs[i]]));
    if (n < 0) n = owned.back().size();
    if (owned.back().size() != n) {
      throw std::invalid_argument(std::string("column '") + kRequiredInputs[i] + "' has " +
                                  std::to_string(owned.back().size()) + " rows, expected " + std::to_string(n));
    }
  }
  for (std::size_t i = 0; i < kOptionalCount; ++i) {
    if (columns.contains(kOptionalInputs[i])) {
      owned.push_back(py::cast<VectorXd>(columns[kOptionalInputs[i]]));
      if (owned.back().size() != n) {
        throw std::invalid_argument(std::string("column '") + kOptionalInputs[i] + "' has " +
                                    std::to_string(owned.back().size()) + " rows, expected " + std::to_string(n));
      }
      data[10 + i] = owned.back().data();
    }
  }
  for (std::size_t i = 0; i < 10; ++i) data[i] = owned[i].data();
  FlagVector stale;
  const bool has_stale = columns.contains("stale_signals");
  if (has_stale) {
    stale = py::cast<FlagVector>(columns["stale_signals"]);
    if (stale.size() != n) throw std::invalid_argument("column 'stale_signals' has the wrong number of rows");
  }
  // One NumPy array per output column, written in place: sequential streams, no copies.
  const auto& cols = float_columns();
  std::vector<py::array_t<double>> arrays;
  std::vector<double*> out_data;
  arrays.reserve(cols.size());
  for (std::size_t c = 0; c < cols.size(); ++c) {
    arrays.emplace_back(n);
    out_data.push_back(arrays.back().mutable_data());
  }
  py::array_t<std::uint32_t> flags_fl_a(n), flags_fr_a(n), vehicle_flags_a(n);
  std::uint32_t* flags_fl = flags_fl_a.mutable_data();
  std::uint32_t* flags_fr = flags_fr_a.mutable_data();
  std::uint32_t* vehicle_flags = vehicle_flags_a.mutable_data();
  {
    py::gil_scoped_release release;
    SensorSample s;
    std::array<double*, kInputCount> dest{};
    for (std::size_t i = 0; i < kInputCount; ++i) dest[i] = input_slot(s, i);
    for (Index k = 0; k < n; ++k) {
      for (std::size_t i = 0; i < kInputCount; ++i) {
        if (data[i]) *dest[i] = data[i][k];
      }
      s.stale_signals = has_stale ? stale[k] : 0u;
      const FrictionState st = est.step(s);
      for (std::size_t c = 0; c < cols.size(); ++c) out_data[c][k] = cols[c].get(st);
      flags_fl[k] = st.fl.flags;
      flags_fr[k] = st.fr.flags;
      vehicle_flags[k] = st.vehicle.flags;
    }
  }
  py::dict out;
  for (std::size_t c = 0; c < cols.size(); ++c) out[py::str(cols[c].name)] = arrays[c];
  out["flags_fl"] = flags_fl_a;
  out["flags_fr"] = flags_fr_a;
  out["vehicle_flags"] = vehicle_flags_a;
  return out;
}

py::list vec(const Eigen::Vector3d& v) { return py::cast(std::vector<double>{v.x(), v.y(), v.z()}); }

py::dict hard_points_dict(const geometry::SuspensionHardPoints& p) {
  py::dict d;
  d["lower_ball_joint"] = vec(p.lower_ball_joint);
  d["upper_strut_mount"] = vec(p.upper_strut_mount);
  d["control_arm_front_bush"] = vec(p.control_arm_front_bush);
  d["control_arm_rear_bush"] = vec(p.control_arm_rear_bush);
  d["contact_patch_centre"] = vec(p.contact_patch_centre);
  d["wheel_centre"] = vec(p.wheel_centre);
  d["steering_arm_ball_joint"] = vec(p.steering_arm_ball_joint);
  d["rack_inner_joint"] = vec(p.rack_inner_joint);
  return d;
}

py::dict load_curve_dict(const tyre::LoadCurve& c) {
  py::dict d;
  d["model"] = c.model == tyre::LoadCurve::Model::table ? "table" : "power_law";
  d["fz"] = c.fz;
  d["values"] = c.values;
  d["power_law_k"] = c.power_law_k;
  d["power_law_n"] = c.power_law_n;
  return d;
}

// The configuration as nested dicts of SI values (what the simulator and notebooks read).
py::dict config_dict(const EstimatorConfig& c) {
  py::dict d;
  d["source"] = c.source;
  d["schema_version"] = c.schema_version;
  py::dict v;
  v["mass"] = c.vehicle.mass, v["yaw_inertia"] = c.vehicle.yaw_inertia;
  v["cg_to_front_axle"] = c.vehicle.cg_to_front_axle, v["cg_to_rear_axle"] = c.vehicle.cg_to_rear_axle;
  v["wheelbase"] = c.vehicle.wheelbase(), v["cg_height"] = c.vehicle.cg_height;
  v["track_width"] = c.vehicle.track_width, v["front_roll_stiffness_share"] = c.vehicle.front_roll_stiffness_share;
  d["vehicle"] = v;
  py::dict s;
  s["ratio"] = c.steering.ratio, s["steering_wheel_angles"] = c.steering.steering_wheel_angles;
  s["wheel_angles"] = c.steering.wheel_angles;
  d["steering"] = s;
  py::dict susp;
  susp["left"] = hard_points_dict(c.suspension_left);
  susp["right"] = hard_points_dict(c.suspension_right);
  susp["right_given"] = c.suspension_right_given;
  d["suspension"] = susp;
  if (c.lever_arm) {
    py::dict l;
    l["steering_angles"] = c.lever_arm->steering_angles(), l["arm_angles"] = c.lever_arm->arm_angles();
    l["lever_arms"] = c.lever_arm->lever_arms();
    d["tie_rod_lever_arm"] = l;
  } else {
    d["tie_rod_lever_arm"] = py::none();
  }
  py::dict t;
  t["name"] = c.tyre.name, t["dynamic_rolling_radius"] = c.tyre.dynamic_rolling_radius;
  t["half_length_source"] = tyre::to_string(c.tyre.half_length_source);
  t["footprint"] = load_curve_dict(c.tyre.footprint);
  t["zero_slip_trail"] = c.tyre.zero_slip_trail ? py::object(load_curve_dict(*c.tyre.zero_slip_trail)) : py::none();
  const bool table = c.tyre.characteristic == CharacteristicKind::table;
  t["characteristic"] = table ? "table" : "brush";
  if (table) {
    py::dict ch;
    ch["provenance"] = c.tyre.characteristic_provenance;
    ch["min_slope"] = c.tyre.characteristic_table.min_slope;
    ch["required_load"] = std::vector<double>{c.tyre.characteristic_table.required_load_min,
                                              c.tyre.characteristic_table.required_load_max};
    py::list curves;
    for (const auto& k : c.tyre.characteristic_table.curves) {
      py::dict e;
      e["load"] = k.load, e["mu"] = k.mu, e["fy_sign"] = k.fy_sign;
      e["utilisation"] = k.utilisation, e["apparent_trail"] = k.apparent_trail;
      curves.append(e);
    }
    ch["curves"] = curves;
    t["characteristic_table"] = ch;
  } else {
    t["characteristic_table"] = py::none();
  }
  d["tyre"] = t;
  py::dict sensors;
  sensors["optical_sensor_position"] = std::vector<double>{c.optical_sensor_position.x(), c.optical_sensor_position.y()};
  py::dict tr;
  tr["load_washer_sensitivity_pc_per_n"] = c.tie_rod.load_washer_sensitivity_pc_per_n;
  tr["amplifier_scale_pc_per_v"] = c.tie_rod.amplifier_scale_pc_per_v;
  tr["amplifier_output_range_v"] = c.tie_rod.amplifier_output_range_v, tr["adc_bits"] = c.tie_rod.adc_bits;
  tr["newton_per_volt"] = c.tie_rod.newton_per_volt(), tr["force_range"] = c.tie_rod.force_range();
  sensors["tie_rod"] = tr;
  py::dict aa;
  aa["differential_sensitivity_v_per_deg"] = c.arm_angle.differential_sensitivity_v_per_deg;
  aa["zero_offset_v"] = c.arm_angle.zero_offset_v, aa["range"] = std::vector<double>{c.arm_angle.range_min, c.arm_angle.range_max};
  sensors["arm_angle"] = aa;
  py::dict wl;
  wl["source"] = c.wheel_load.source == WheelLoadSource::arm_angle_table ? "arm_angle_table" : "load_transfer_model";
  wl["arm_angles"] = c.wheel_load.arm_angles, wl["loads"] = c.wheel_load.loads;
  wl["valid"] = std::vector<double>{c.wheel_load.valid_min, c.wheel_load.valid_max};
  sensors["wheel_load"] = wl;
  d["sensors"] = sensors;
  const TuningConfig& e = c.estimator;
  py::dict est;
  est["min_speed"] = e.min_speed, est["adhesion_min"] = e.adhesion_min, est["adhesion_max"] = e.adhesion_max;
  est["min_mu_used"] = e.min_mu_used, est["min_lateral_force"] = e.min_lateral_force;
  est["yaw_acceleration_cutoff_hz"] = e.yaw_acceleration_cutoff_hz, est["signal_timeout_s"] = e.signal_timeout_s;
  {
    const auto& vl = e.vertical_load_moment;
    est["vertical_load_moment"] = vl.mode == geometry::VerticalLoadMoment::none       ? "none"
                                  : vl.mode == geometry::VerticalLoadMoment::absolute ? "absolute"
                                                                                      : "relative_to_reset";
    est["vertical_load_reset_load"] = vl.reset_load;
    est["vertical_load_reset_arm_angle"] = vl.reset_arm_angle;
  }
  py::dict sd;
  sd["lateral_force"] = e.input_std.lateral_force, sd["aligning_moment"] = e.input_std.aligning_moment;
  sd["wheel_load"] = e.input_std.wheel_load, sd["half_length"] = e.input_std.half_length;
  est["input_std"] = sd;
  py::dict f;
  f["initial_mu"] = e.fusion.initial_mu, f["initial_std"] = e.fusion.initial_std;
  f["process_noise_per_sqrt_s"] = e.fusion.process_noise_per_sqrt_s, f["outlier_gate_sigma"] = e.fusion.outlier_gate_sigma;
  f["follow_time_s"] = e.fusion.follow_time_s, f["min_std"] = e.fusion.min_std;
  est["fusion"] = f;
  py::dict tl;
  tl["enabled"] = e.trail_learner.enabled, tl["fz_bin_edges"] = e.trail_learner.fz_bin_edges;
  tl["min_lateral_force"] = e.trail_learner.min_lateral_force, tl["max_mu_used"] = e.trail_learner.max_mu_used;
  tl["max_slip_angle"] = e.trail_learner.max_slip_angle, tl["min_samples"] = e.trail_learner.min_samples;
  tl["forgetting_time_s"] = e.trail_learner.forgetting_time_s;
  tl["trail_bounds"] = std::vector<double>{e.trail_learner.trail_min, e.trail_learner.trail_max};
  est["trail_learner"] = tl;
  d["estimator"] = est;
  return d;
}

std::string config_repr(const EstimatorConfig& c) {
  std::ostringstream os;
  os.precision(6);
  os << "EstimatorConfig(source='" << c.source << "', mass=" << c.vehicle.mass << " kg, wheelbase="
     << c.vehicle.wheelbase() << " m, steering=" << (c.steering.steering_wheel_angles.empty() ? "ratio " : "table")
     << (c.steering.steering_wheel_angles.empty() ? std::to_string(c.steering.ratio) : std::string())
     << ", lever_arm=" << (c.lever_arm ? "table" : "computed") << ", tyre='" << c.tyre.name
     << "', half_length_source=" << tyre::to_string(c.tyre.half_length_source) << ", wheel_load="
     << (c.wheel_load.source == WheelLoadSource::arm_angle_table ? "arm_angle_table" : "load_transfer_model")
     << ", characteristic=" << (c.tyre.characteristic == CharacteristicKind::table ? "table" : "brush")
     << ", trail_learner=" << (c.estimator.trail_learner.enabled ? "on" : "off") << ")";
  return os.str();
}

}  // namespace

void bind_estimator(py::module_& m) {
  // ConfigError(ValueError) with the offending key path as .key_path.
  static PyObject* config_error = PyErr_NewException("tyrefric._core.estimator.ConfigError", PyExc_ValueError, nullptr);
  m.attr("ConfigError") = py::handle(config_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      py::object instance = py::reinterpret_steal<py::object>(PyObject_CallFunction(config_error, "s", e.what()));
      if (!instance) return;  // the Python error from the call is already set
      instance.attr("key_path") = py::str(e.key_path());
      PyErr_SetObject(config_error, instance.ptr());
    }
  });

  py::class_<EstimatorConfig>(m, "EstimatorConfig", "A validated estimator configuration (SI inside).")
      .def_readonly("source", &EstimatorConfig::source)
      .def_property_readonly("has_can", [](const EstimatorConfig& c) { return c.can.has_value(); },
                             "True if the file has a [can] section (needed by tyrefric.replay).")
      .def("to_dict", &config_dict, "The configuration as nested dicts of SI values.")
      .def("__repr__", &config_repr);

  m.def("load_config", &load_config, py::arg("path"), py::arg("dbc_directory") = "",
        "Read and validate a configuration file ([can] DBC names resolve in dbc_directory).");
  m.def("load_config_string", &load_config_string, py::arg("text"), py::arg("source_name") = "<string>",
        py::arg("dbc_directory") = "", "Validate a configuration given as TOML text.");
  m.def("installed_default_config_path", &installed_default_config_path);

  py::class_<FrictionEstimator>(m, "FrictionEstimator")
      .def(py::init<const EstimatorConfig&>(), py::arg("config"))
      .def("step", [](FrictionEstimator& e, const py::dict& d) { return state_to_dict(e.step(sample_from_dict(d))); },
           py::arg("sample"))
      .def("run", &run_columns, py::arg("columns"),
           "Step through equal-length columns (dict of 1-D arrays); returns a dict of output arrays.")
      .def("reset", &FrictionEstimator::reset)
      .def_property_readonly("config", &FrictionEstimator::config);

  py::dict flags;
  for (Flag f : kAllFlags) flags[to_string(f)] = bit(f);
  m.attr("FLAGS") = flags;
  m.attr("BLOCKING_FLAGS") = kBlockingFlags;
  m.attr("FAULT_FLAGS") = kFaultFlags;
  py::list signals;
  for (std::size_t i = 0; i < kSignalCount; ++i) signals.append(to_string(static_cast<Signal>(i)));
  m.attr("SIGNALS") = signals;
  m.attr("OUTPUT_COLUMNS") = output_columns();
  m.def("flag_names", &flag_names, py::arg("mask"));
}

}  // namespace tyrefric::bindings
