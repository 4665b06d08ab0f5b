// Python bindings of the estimator area: the validated configuration, FrictionEstimator with
// per-sample step (dict in, dict out) and a batch run over NumPy columns (loop in C++, GIL
// released), the flag names, and ConfigError as a ValueError subclass carrying key_path.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <array>
#include <cstring>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "batch.hpp"
#include "bind.hpp"
#include "tyrefric/estimator/columns.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"
#include "tyrefric/estimator/wheel_inversion.hpp"

namespace py = pybind11;
using Eigen::Index;
using Eigen::VectorXd;
using RowsIn = Eigen::Ref<const VectorXd>;

namespace tyrefric::bindings {
namespace {
using namespace tyrefric::estimator;

// The inputs and outputs come from estimator/columns.hpp (generated from schema.hpp).
std::string known_keys_message() {
  std::string out;
  for (const auto& in : kInputSignals) {
    out += std::string(out.empty() ? "" : ", ") + in.name + (in.presence == Presence::optional ? " (optional)" : "");
  }
  return out + ", stale_signals (optional), age_s (optional)";
}

// A Python value as a double, or a TypeError naming the input and what it got.
double number(const py::handle& value, const char* key) {
  if (!value.is_none() && !PyUnicode_Check(value.ptr()) && !PyBytes_Check(value.ptr())) {
    const double v = PyFloat_AsDouble(value.ptr());
    if (!(v == -1.0 && PyErr_Occurred())) return v;
    PyErr_Clear();
  }
  throw py::type_error(std::string("input '") + key + "': expected a number, got " +
                       py::str(py::type::of(value).attr("__name__")).cast<std::string>() + " " +
                       py::repr(value).cast<std::string>());
}

SensorSample sample_from_dict(const py::dict& d) {
  SensorSample s;
  std::size_t used = 0;
  for (const auto& in : kInputSignals) {
    if (!d.contains(in.name)) {
      if (in.presence == Presence::optional) continue;
      throw py::key_error(std::string("missing input '") + in.name + "'; expected " + known_keys_message());
    }
    s.*in.member = number(d[in.name], in.name);
    ++used;
  }
  if (d.contains("stale_signals")) {
    const py::object v = d["stale_signals"];
    try {
      s.stale_signals = py::cast<std::uint32_t>(v);
    } catch (const py::cast_error&) {
      throw py::type_error("input 'stale_signals': expected an integer bit mask, got " + py::repr(v).cast<std::string>());
    }
    ++used;
  }
  if (d.contains("age_s")) {
    std::vector<double> ages;
    try {
      ages = py::cast<std::vector<double>>(d["age_s"]);
    } catch (const py::cast_error&) {
      throw py::type_error("input 'age_s': expected a sequence of " + std::to_string(kSignalCount) + " numbers");
    }
    if (ages.size() != kSignalCount) {
      throw std::invalid_argument("age_s: expected " + std::to_string(kSignalCount) + " ages, got " +
                                  std::to_string(ages.size()));
    }
    std::copy(ages.begin(), ages.end(), s.age_s.begin());
    ++used;
  }
  if (used != d.size()) {
    for (auto item : d) {
      const std::string key = py::str(item.first).cast<std::string>();
      bool known = key == "stale_signals" || key == "age_s";
      for (const auto& in : kInputSignals) known = known || key == in.name;
      if (!known) throw py::key_error("unknown input '" + key + "'; expected " + known_keys_message());
    }
  }
  return s;
}

py::dict state_to_dict(const FrictionState& st) {
  py::dict out;
  for (const auto& c : kOutputColumns) {
    if (c.kind == ColumnKind::flags) {
      out[c.name] = c.flags(st);
    } else {
      out[c.name] = c.value(st);
    }
  }
  return out;
}

using FlagVector = Eigen::Matrix<std::uint32_t, Eigen::Dynamic, 1>;
using InputArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// One column of run()'s input as contiguous float64 (no copy when it already is), or a TypeError
// naming it.
InputArray input_column(const py::dict& columns, const char* key) {
  InputArray column = InputArray::ensure(columns[key]);
  if (!column || column.ndim() != 1) {
    throw py::type_error(std::string("input column '") + key + "': expected a 1-D array of numbers");
  }
  return column;
}

// Where each output column's value lives in FrictionState, in kOutputColumns order. Generated from
// the schema rows the column table is generated from, and checked against that table's getters
// once, so run() copies fields straight from the state instead of calling 73 getters per row.
struct OutputSlot {
  std::ptrdiff_t offset;  // bytes from the start of FrictionState
  ColumnKind kind;
};
using OutputSlots = std::array<OutputSlot, kOutputColumnCount>;

// t, two columns per wheel row, one per vehicle row, three flag words: the layout of columns.hpp.
constexpr std::size_t kSchemaColumnCount = 1 + 3
#define TYREFRIC_X(name, unit, can_signal, doc) +2
    TYREFRIC_WHEEL_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
#define TYREFRIC_X(name, unit, doc) +1
        TYREFRIC_VEHICLE_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
    ;
static_assert(kSchemaColumnCount == kOutputColumnCount, "estimator/columns.hpp has a column the schema lacks");

OutputSlots make_output_slots() {
  static const FrictionState probe{};
  const char* base = reinterpret_cast<const char*>(&probe);
  const auto at = [base](const void* field, ColumnKind kind) {
    return OutputSlot{static_cast<const char*>(field) - base, kind};
  };
  OutputSlots slots{};
  std::size_t i = 0;
  slots[i++] = at(&probe.t, ColumnKind::real);
#define TYREFRIC_X(name, unit, can_signal, doc)           \
  slots[i++] = at(&probe.fl.name, ColumnKind::real); \
  slots[i++] = at(&probe.fr.name, ColumnKind::real);
  TYREFRIC_WHEEL_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
#define TYREFRIC_X(name, unit, doc) slots[i++] = at(&probe.vehicle.name, ColumnKind::real);
  TYREFRIC_VEHICLE_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
  slots[i++] = at(&probe.fl.flags, ColumnKind::flags);
  slots[i++] = at(&probe.fr.flags, ColumnKind::flags);
  slots[i++] = at(&probe.vehicle.flags, ColumnKind::flags);
  // A distinct value in every slot must come back out of the column's own getter.
  FrictionState marked{};
  char* out = reinterpret_cast<char*>(&marked);
  for (std::size_t c = 0; c < kOutputColumnCount; ++c) {
    const double v = static_cast<double>(c) + 0.25;
    const auto w = static_cast<std::uint32_t>(c + 1);
    if (slots[c].kind == ColumnKind::real) std::memcpy(out + slots[c].offset, &v, sizeof v);
    if (slots[c].kind == ColumnKind::flags) std::memcpy(out + slots[c].offset, &w, sizeof w);
  }
  for (std::size_t c = 0; c < kOutputColumnCount; ++c) {
    const OutputColumn& col = kOutputColumns[c];
    const bool same = col.kind == slots[c].kind &&
                      (col.kind == ColumnKind::real ? col.value(marked) == static_cast<double>(c) + 0.25
                                                    : col.flags(marked) == static_cast<std::uint32_t>(c + 1));
    if (!same) throw std::logic_error(std::string("run(): the output slot of column '") + col.name +
                                      "' does not match estimator/columns.hpp");
  }
  return slots;
}

const OutputSlots& output_slots() {
  static const OutputSlots slots = make_output_slots();
  return slots;
}

// The output columns a caller asked for, as indices into kOutputColumns in table order (all when
// `names` is None); an unknown or repeated name is a ValueError naming it.
std::vector<std::size_t> selected_outputs(const py::object& names) {
  std::vector<std::size_t> picked;
  if (names.is_none()) {
    for (std::size_t c = 0; c < kOutputColumnCount; ++c) picked.push_back(c);
    return picked;
  }
  std::vector<bool> wanted(kOutputColumnCount, false);
  for (const auto& item : names) {
    const std::string name = py::str(item).cast<std::string>();
    std::size_t c = 0;
    while (c < kOutputColumnCount && name != kOutputColumns[c].name) ++c;
    if (c == kOutputColumnCount) {
      std::string all;
      for (const auto& col : kOutputColumns) all += std::string(all.empty() ? "" : ", ") + col.name;
      throw std::invalid_argument("unknown output column '" + name + "'; expected some of " + all);
    }
    if (wanted[c]) throw std::invalid_argument("output column '" + name + "' requested twice");
    wanted[c] = true;
  }
  for (std::size_t c = 0; c < kOutputColumnCount; ++c) {
    if (wanted[c]) picked.push_back(c);
  }
  return picked;
}

// run(): every selected real column in one (columns, rows) float64 block and every selected flag
// column in one (columns, rows) uint32 block, each column a contiguous row of its block, written
// in place while stepping (no per-column arrays, no copy afterwards).
py::tuple run_columns(FrictionEstimator& est, std::mutex& busy, const py::dict& columns, const py::object& outputs) {
  const std::vector<std::size_t> picked = selected_outputs(outputs);
  Index n = -1;
  std::vector<InputArray> owned;
  owned.reserve(kSignalCount);
  std::array<const double*, kSignalCount> data{};
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    const InputDescriptor& in = kInputSignals[i];
    if (!columns.contains(in.name)) {
      if (in.presence == Presence::required) throw py::key_error(std::string("missing input column '") + in.name + "'");
      continue;
    }
    owned.push_back(input_column(columns, in.name));
    const auto rows = static_cast<Index>(owned.back().shape(0));
    if (n < 0) n = rows;
    if (rows != n) {
      throw std::invalid_argument(std::string("column '") + in.name + "' has " + std::to_string(rows) +
                                  " rows, expected " + std::to_string(n));
    }
    data[i] = owned.back().data();
  }
  FlagVector stale;
  const bool has_stale = columns.contains("stale_signals");
  if (has_stale) {
    try {
      stale = py::cast<FlagVector>(columns["stale_signals"]);
    } catch (const py::cast_error&) {
      throw py::type_error("input column 'stale_signals': expected a 1-D array of unsigned integers");
    }
    if (stale.size() != n) throw std::invalid_argument("column 'stale_signals' has the wrong number of rows");
  }
  const OutputSlots& slots = output_slots();
  py::list real_names, flag_names;
  std::vector<std::ptrdiff_t> real_offsets, flag_offsets;
  for (std::size_t c : picked) {
    const bool flags = slots[c].kind == ColumnKind::flags;
    (flags ? flag_names : real_names).append(kOutputColumns[c].name);
    (flags ? flag_offsets : real_offsets).push_back(slots[c].offset);
  }
  const auto n_real = static_cast<py::ssize_t>(real_offsets.size());
  const auto n_flag = static_cast<py::ssize_t>(flag_offsets.size());
  py::array_t<double> reals({n_real, static_cast<py::ssize_t>(n)});
  py::array_t<std::uint32_t> words({n_flag, static_cast<py::ssize_t>(n)});
  double* real_out = reals.mutable_data();
  std::uint32_t* word_out = words.mutable_data();
  {
    py::gil_scoped_release release;
    // One run at a time per estimator: its state is sequential (a second thread waits).
    std::lock_guard<std::mutex> lock(busy);
    SensorSample s;
    for (Index k = 0; k < n; ++k) {
      for (std::size_t i = 0; i < kSignalCount; ++i) {
        if (data[i]) s.*kInputSignals[i].member = data[i][k];
      }
      s.stale_signals = has_stale ? stale[k] : 0u;
      const FrictionState st = est.step(s);
      const char* field = reinterpret_cast<const char*>(&st);
      for (py::ssize_t j = 0; j < n_real; ++j) std::memcpy(real_out + j * n + k, field + real_offsets[j], sizeof(double));
      for (py::ssize_t j = 0; j < n_flag; ++j) {
        std::memcpy(word_out + j * n + k, field + flag_offsets[j], sizeof(std::uint32_t));
      }
    }
  }
  return py::make_tuple(real_names, reals, flag_names, words);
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
  s["toe_in"] = c.steering.alignment.toe_in, s["compliance_steer"] = c.steering.alignment.compliance_steer;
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
      if (!k.slip_angle.empty()) e["slip_angle"] = k.slip_angle;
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
  est["mu_max"] = e.mu_max, est["lower_bound_sigmas"] = e.lower_bound_sigmas;
  est["upper_bound_sigmas"] = e.upper_bound_sigmas, est["model_upper_bound_sigmas"] = e.model_upper_bound_sigmas;
  {
    const auto& vl = e.vertical_load_moment;
    est["vertical_load_moment"] = vl.mode == geometry::VerticalLoadMoment::none       ? "none"
                                  : vl.mode == geometry::VerticalLoadMoment::absolute ? "absolute"
                                                                                      : "relative_to_reset";
    est["vertical_load_reset_load"] = vl.reset_load;
    est["vertical_load_reset_arm_angle"] = vl.reset_arm_angle;
    est["vertical_load_reset_lateral_force"] = vl.reset_lateral_force;
    est["vertical_load_reset_aligning_moment"] = vl.reset_aligning_moment;
  }
  py::dict sd;
  sd["lateral_force"] = e.input_std.lateral_force, sd["aligning_moment"] = e.input_std.aligning_moment;
  sd["wheel_load"] = e.input_std.wheel_load, sd["half_length"] = e.input_std.half_length;
  est["input_std"] = sd;
  py::dict me;
  me["lateral_force_relative"] = e.model_error.lateral_force_relative, me["trail_relative"] = e.model_error.trail_relative;
  me["aligning_moment"] = e.model_error.aligning_moment, me["reset_moment"] = e.model_error.reset_moment;
  est["model_error"] = me;
  py::dict f;
  f["initial_mu"] = e.fusion.initial_mu, f["initial_std"] = e.fusion.initial_std;
  f["process_noise_per_sqrt_s"] = e.fusion.process_noise_per_sqrt_s, f["outlier_gate_sigma"] = e.fusion.outlier_gate_sigma;
  f["follow_time_s"] = e.fusion.follow_time_s, f["min_std"] = e.fusion.min_std;
  f["change_drift_sigma"] = e.fusion.change_drift_sigma, f["change_threshold_sigma"] = e.fusion.change_threshold_sigma;
  f["trail_contradiction_sigma"] = e.fusion.trail_contradiction_sigma;
  f["min_updates"] = e.fusion.min_updates;
  f["linearise_lower_bounds"] = e.fusion.linearise_lower_bounds;
  f["moment_jump_sigmas"] = e.fusion.moment_jump_sigmas;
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
      .def_property_readonly("has_can", [](const EstimatorConfig&) { return false; },
                             "True if the file has a [can] section (needed by tyrefric.replay).")
      .def("to_dict", &config_dict, "The configuration as nested dicts of SI values.")
      .def("__repr__", &config_repr)
      .def("__copy__", [](const EstimatorConfig& c) { return EstimatorConfig(c); })
      .def("__deepcopy__", [](const EstimatorConfig& c, const py::dict&) { return EstimatorConfig(c); }, py::arg("memo"))
      // Pickled as the TOML text it was validated from, validated again on unpickling.
      .def(py::pickle([](const EstimatorConfig& c) { return py::make_tuple(c.document, c.source); },
                      [](const py::tuple& t) {
                        if (t.size() != 2) throw std::invalid_argument("EstimatorConfig: bad pickle state");
                        return load_config_string(t[0].cast<std::string>(), t[1].cast<std::string>());
                      }));

  m.def("load_config", &load_config, py::arg("path"),
        "Read and validate a configuration file (the estimator's sections; [can] is the pipeline's).");
  m.def("load_config_string", &load_config_string, py::arg("text"), py::arg("source_name") = "<string>",
        "Validate a configuration given as TOML text (the estimator's sections).");
  m.def("installed_default_config_path", &installed_default_config_path);
  output_slots();  // checks the slot table against the column getters at import

  // One estimator and the lock that keeps its state sequential: run() and step() from two
  // threads take turns (the GIL is released while the C++ loop runs).
  struct BoundEstimator {
    explicit BoundEstimator(const EstimatorConfig& c) : core(c) {}
    BoundEstimator(const BoundEstimator& other) : core(other.core) {}
    FrictionEstimator core;
    std::mutex busy;
  };
  py::class_<BoundEstimator>(m, "FrictionEstimator")
      .def(py::init<const EstimatorConfig&>(), py::arg("config"))
      .def("step",
           [](BoundEstimator& e, const py::dict& d) {
             const SensorSample s = sample_from_dict(d);
             FrictionState st;
             {
               py::gil_scoped_release release;
               std::lock_guard<std::mutex> lock(e.busy);
               st = e.core.step(s);
             }
             return state_to_dict(st);
           },
           py::arg("sample"))
      .def("run",
           [](BoundEstimator& e, const py::dict& columns, const py::object& outputs) {
             return run_columns(e.core, e.busy, columns, outputs);
           },
           py::arg("columns"), py::arg("outputs") = py::none(),
           "Step through equal-length columns (dict of 1-D arrays). Returns (real column names, float64 "
           "block, flag column names, uint32 block); each block is (columns, rows), one contiguous row per "
           "output column, in OUTPUT_COLUMNS order. outputs: names of the columns to fill (default all). "
           "Calls from several threads on one estimator run one after the other.")
      .def("reset",
           [](BoundEstimator& e) {
             py::gil_scoped_release release;
             std::lock_guard<std::mutex> lock(e.busy);
             e.core.reset();
           })
      .def("copy",
           [](BoundEstimator& e) {
             py::gil_scoped_release release;
             std::lock_guard<std::mutex> lock(e.busy);
             return std::make_unique<BoundEstimator>(e);
           },
           "An independent estimator with a copy of this one's state.")
      .def_property_readonly("config", [](const BoundEstimator& e) { return e.core.config(); })
      .def_property_readonly("fault_flags", [](const BoundEstimator& e) { return e.core.fault_flags(); },
                             "The flags that make the estimate unknown with this configuration.");

  // The data contract (estimator/schema.hpp) for Python's constants.
  py::list inputs;
  for (const auto& in : kInputSignals) {
    py::dict d;
    d["name"] = in.name, d["required"] = in.presence == Presence::required, d["unit"] = in.unit;
    d["description"] = in.description;
    inputs.append(d);
  }
  m.attr("INPUTS") = inputs;
  py::list outputs;
  for (const auto& c : kOutputColumns) {
    py::dict d;
    d["name"] = c.name, d["flags"] = c.kind == ColumnKind::flags, d["unit"] = c.unit, d["description"] = c.description;
    d["can_signal"] = c.can_signal ? py::object(py::str(c.can_signal)) : py::object(py::none());
    outputs.append(d);
  }
  m.attr("OUTPUTS") = outputs;
  py::list flag_table;
  for (const auto& f : kFlagTable) {
    py::dict d;
    d["name"] = f.name, d["bit"] = bit(f.flag), d["description"] = f.description;
    d["role"] = f.role == FlagRole::fault ? "fault" : f.role == FlagRole::regime ? "regime" : "info";
    flag_table.append(d);
  }
  m.attr("FLAG_TABLE") = flag_table;

  py::dict flags;
  for (Flag f : kAllFlags) flags[to_string(f)] = bit(f);
  m.attr("FLAGS") = flags;
  m.attr("BLOCKING_FLAGS") = kBlockingFlags;
  m.attr("FAULT_FLAGS") = kFaultFlags;
  py::list signals;
  for (std::size_t i = 0; i < kSignalCount; ++i) signals.append(to_string(static_cast<Signal>(i)));
  m.attr("SIGNALS") = signals;
  std::vector<std::string> columns;
  for (const auto& c : kOutputColumns) columns.emplace_back(c.name);
  m.attr("OUTPUT_COLUMNS") = columns;
  m.def("flag_names", &flag_names, py::arg("mask"));

  // One wheel's inversion exactly as the estimator's step runs it (docs/method.md 6), over columns,
  // so that a study reads the per-sample sigmas and value from the one rule instead of writing them
  // again. The left tyre's convention: for the right wheel the caller mirrors Fy and Mz, as step() does.
  m.def("wheel_inversion_batch", [](const EstimatorConfig& c, RowsIn fy, RowsIn mz, RowsIn fz, RowsIn half_length) {
    require_same_length({{"fy", fy.size()}, {"mz", mz.size()}, {"fz", fz.size()}, {"half_length", half_length.size()}});
    const WheelInversion inversion(c);
    using R = WheelInversionResult;
    return batch(
        fy.size(), [&](Index i) { return inversion.invert(fy[i], mz[i], fz[i], half_length[i]); },
        field("adhesion_fraction", &R::adhesion_fraction), field("trail", &R::trail),
        field("mu_potential_mz", &R::mu_potential_mz), field("mu_potential_fy", &R::mu_potential_fy),
        field("mu_potential", &R::mu_potential), field("mu_potential_std", &R::mu_potential_std),
        field("mu_potential_model_std", &R::mu_potential_model_std), field("mu_used", &R::mu_used),
        field("mu_used_std", &R::mu_used_std), field("fy_std", &R::fy_std), field("mz_std", &R::mz_std),
        field("fy_model_std", &R::fy_model_std), field("mz_model_std", &R::mz_model_std),
        field("flags", &R::flags), field("observable", &R::observable), field("upper_bounded", &R::upper_bounded));
  }, py::arg("config"), py::arg("fy"), py::arg("mz"), py::arg("fz"), py::arg("half_length"));
}

}  // namespace tyrefric::bindings
