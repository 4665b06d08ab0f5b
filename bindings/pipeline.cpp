// Python bindings of the CAN → estimator pipeline (tyrefric.replay): candump logs or frame
// arrays (python-can messages) through the same C++ path as tyrefric-ecu (read, decode,
// supervise, sample at the configured rate, estimate), with the GIL released in the loop.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "bind.hpp"
#include "tyrefric/pipeline/can_estimator.hpp"
#include "tyrefric/pipeline/candump_replay.hpp"
#include "tyrefric/pipeline/config.hpp"
#include "tyrefric/pipeline/estimate_output.hpp"
#include "tyrefric/pipeline/replay_loop.hpp"
#include "tyrefric/estimator/columns.hpp"

namespace py = pybind11;

namespace tyrefric::bindings {
namespace {

using estimator::ColumnKind;
using estimator::kOutputColumnCount;
using estimator::kOutputColumns;
using pipeline::PipelineConfig;

// Output columns collected while the pipeline runs (growth is fine here: this is the
// offline path; the pipeline's own loop stays allocation-free).
struct Collector {
  std::vector<double> reals[kOutputColumnCount];
  std::vector<std::uint32_t> words[kOutputColumnCount];
  std::vector<std::uint32_t> stale;
  void operator()(const pipeline::Estimate& e) {
    for (std::size_t c = 0; c < kOutputColumnCount; ++c) {
      if (kOutputColumns[c].kind == ColumnKind::flags) {
        words[c].push_back(kOutputColumns[c].flags(e.state));
      } else {
        reals[c].push_back(kOutputColumns[c].value(e.state));
      }
    }
    stale.push_back(e.input.stale_signals);
  }
};

template <typename T>
py::array_t<T> to_array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

py::dict stats_dict(const PipelineConfig& cfg, const pipeline::CanEstimatorPipeline& p) {
  py::dict d;
  const auto& c = p.counters();
  const auto& s = p.supervisor().counters();
  py::dict per_bus, changes, drops;
  for (std::size_t b = 0; b < p.bus_count(); ++b) {
    per_bus[py::str(cfg.can->buses[b].name)] = c.frames_per_bus[b];
    drops[py::str(cfg.can->buses[b].name)] = c.drops_per_bus[b];
    changes[py::str(cfg.can->buses[b].name)] = p.bus_state_changes(b);
  }
  d["frames"] = c.frames;
  d["frames_per_bus"] = per_bus;
  d["drops_per_bus"] = drops;
  d["unknown_bus_frames"] = c.unknown_bus_frames;
  d["decode_errors"] = s.decode_errors;
  d["unknown_ids"] = s.unknown_ids;
  d["counter_gaps"] = s.counter_gaps;
  d["checksum_failures"] = s.checksum_failures;
  d["time_reversals"] = s.time_reversals;
  d["late_frames"] = c.late_frames;
  d["time_jumps"] = c.time_jumps;
  d["estimates"] = c.estimates;
  d["stale_samples"] = c.stale_samples;
  d["stale_periods"] = c.stale_periods;
  d["bus_state_changes"] = changes;
  d["rate_hz"] = 1e9 / static_cast<double>(p.period_ns());
  return d;
}

py::dict result(const PipelineConfig& cfg, const pipeline::CanEstimatorPipeline& p, const Collector& out) {
  py::dict d;
  for (std::size_t c = 0; c < kOutputColumnCount; ++c) {
    if (kOutputColumns[c].kind == ColumnKind::flags) {
      d[kOutputColumns[c].name] = to_array(out.words[c]);
    } else {
      d[kOutputColumns[c].name] = to_array(out.reals[c]);
    }
  }
  d["stale_signals"] = to_array(out.stale);
  d["stats"] = stats_dict(cfg, p);
  return d;
}

py::dict replay_logs(const PipelineConfig& cfg, const std::vector<std::string>& paths,
                     const std::vector<std::string>& buses) {
  pipeline::CanEstimatorPipeline p(cfg);  // throws without [can]
  if (buses.size() != paths.size()) throw std::invalid_argument("replay: one bus name (or \"\") per log");
  std::vector<pipeline::ReplayLog> logs;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (buses[i].empty()) {
      logs.push_back({paths[i], -1});
    } else {
      logs.push_back(pipeline::logs_by_bus_name(*cfg.can, {{buses[i], paths[i]}}).front());
    }
  }
  pipeline::CandumpReplay r(logs, *cfg.can);
  Collector out;
  constexpr std::int64_t kNoFrame = std::numeric_limits<std::int64_t>::min();
  std::int64_t first = kNoFrame;  // time stamp of the log's first frame [ns]: the results' time origin
  {
    py::gil_scoped_release release;
    pipeline::run_replay(r, p, [&](const pipeline::Estimate& e) noexcept { out(e); },
                         [&](const can::Frame& f) noexcept {
                           if (first == kNoFrame) first = f.t_ns;
                           return true;
                         });
  }
  py::dict d = result(cfg, p, out);
  py::dict stats = d["stats"];
  stats["bad_lines"] = r.stats().bad_lines;
  stats["kernel_drops"] = r.stats().kernel_drops;
  stats["unknown_interface"] = r.stats().unknown_interface;
  stats["bad_line_examples"] = r.error_lines();
  if (first == kNoFrame) {
    stats["first_frame_ns"] = py::none();
  } else {
    stats["first_frame_ns"] = first;
  }
  stats["interfaces_seen"] = r.interfaces_seen();
  stats["lines"] = r.lines();
  return d;
}

py::dict run_frames(const PipelineConfig& cfg, py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> t_ns,
                    py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> bus,
                    const std::vector<std::string>& bus_names,
                    py::array_t<std::uint32_t, py::array::c_style | py::array::forcecast> ids,
                    py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> extended,
                    py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> kind,
                    py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> fd,
                    py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> data,
                    py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> lengths) {
  pipeline::CanEstimatorPipeline p(cfg);
  const py::ssize_t n = ids.shape(0);
  if (t_ns.shape(0) != n || bus.shape(0) != n || extended.shape(0) != n || kind.shape(0) != n || fd.shape(0) != n ||
      lengths.shape(0) != n) {
    throw std::invalid_argument("frames: every array needs one entry per frame (" + std::to_string(n) + ")");
  }
  if (data.ndim() != 2 || data.shape(0) != n || data.shape(1) < 8 || data.shape(1) > 64) {
    throw std::invalid_argument("frames: data must be [n, 8..64] bytes");
  }
  // Channel names → configured bus (by bus name or interface); others are not taken.
  std::vector<std::uint8_t> bus_of(256, pipeline::CandumpReplay::kUnknownBus);
  for (std::size_t i = 0; i < bus_names.size() && i < 256; ++i) {
    const int b = p.supervisor().bus_index(bus_names[i]);
    if (b >= 0) bus_of[i] = static_cast<std::uint8_t>(b);
  }
  const auto width = static_cast<std::size_t>(data.shape(1));
  const std::int64_t* t = t_ns.data();
  const std::uint8_t *bu = bus.data(), *ex = extended.data(), *ki = kind.data(), *fdp = fd.data(), *dp = data.data(),
                     *len = lengths.data();
  const std::uint32_t* id = ids.data();
  Collector out;
  {
    py::gil_scoped_release release;
    auto sink = [&](const pipeline::Estimate& e) noexcept { out(e); };
    std::int64_t last = 0;
    for (py::ssize_t k = 0; k < n; ++k) {
      can::Frame f;
      f.t_ns = t[k];
      f.id = id[k];
      f.extended = ex[k] != 0;
      f.kind = ki[k] == 2 ? can::FrameKind::error : ki[k] == 1 ? can::FrameKind::remote : can::FrameKind::data;
      f.fd = fdp[k] != 0;
      f.length = static_cast<std::uint8_t>(std::min<std::size_t>(len[k], f.fd ? 64 : 8));
      f.bus = bus_of[bu[k]];
      f.clock = can::ClockDomain::file;
      if (f.kind != can::FrameKind::remote) std::memcpy(f.data.data(), dp + static_cast<std::size_t>(k) * width, std::min<std::size_t>(f.length, width));
      if (k == 0 || f.t_ns > last) last = f.t_ns;
      p.push(f, sink);
    }
    if (n > 0) p.advance_to(last, sink);
  }
  return result(cfg, p, out);
}

// A pipeline fed one frame at a time (python-can bus or an endless iterator): each push
// returns the estimates whose ticks that frame's time stamp completed.
class FrameStream {
 public:
  explicit FrameStream(const PipelineConfig& cfg) : cfg_(cfg), p_(cfg_) {}

  py::list push(std::int64_t t_ns, int bus, std::uint32_t id, bool extended, int kind, bool fd, py::bytes data) {
    can::Frame f;
    f.t_ns = t_ns;
    f.id = id;
    f.extended = extended;
    f.kind = kind == 2 ? can::FrameKind::error : kind == 1 ? can::FrameKind::remote : can::FrameKind::data;
    f.fd = fd;
    f.bus = bus >= 0 && static_cast<std::size_t>(bus) < p_.bus_count() ? static_cast<std::uint8_t>(bus)
                                                                       : pipeline::CandumpReplay::kUnknownBus;
    f.clock = can::ClockDomain::file;
    const std::string payload = data;
    const std::size_t n = std::min<std::size_t>(payload.size(), fd ? 64 : 8);
    f.length = static_cast<std::uint8_t>(n);
    if (f.kind != can::FrameKind::remote) std::memcpy(f.data.data(), payload.data(), n);
    if (!any_ || t_ns > last_) last_ = t_ns;
    any_ = true;
    Collector out;
    p_.push(f, [&](const pipeline::Estimate& e) noexcept { out(e); });
    return rows(out);
  }
  // Runs the ticks up to the last time stamp seen (end of input).
  py::list finish() {
    Collector out;
    if (any_) p_.advance_to(last_, [&](const pipeline::Estimate& e) noexcept { out(e); });
    return rows(out);
  }
  py::dict stats() const { return stats_dict(cfg_, p_); }

 private:
  static py::list rows(const Collector& out) {
    py::list list;
    for (std::size_t k = 0; k < out.stale.size(); ++k) {
      py::tuple row(kOutputColumnCount + 1);  // OUTPUT_COLUMNS order, then stale_signals
      for (std::size_t c = 0; c < kOutputColumnCount; ++c) {
        if (kOutputColumns[c].kind == ColumnKind::flags) {
          row[c] = out.words[c][k];
        } else {
          row[c] = out.reals[c][k];
        }
      }
      row[kOutputColumnCount] = out.stale[k];
      list.append(row);
    }
    return list;
  }
  PipelineConfig cfg_;
  pipeline::CanEstimatorPipeline p_;
  std::int64_t last_ = 0;
  bool any_ = false;
};

py::list can_buses(const PipelineConfig& cfg) {
  if (!cfg.can) throw std::invalid_argument("configuration " + cfg.source + ": no [can] section");
  py::list out;
  for (const auto& b : cfg.can->buses) out.append(py::make_tuple(b.name, b.interface));
  return out;
}

// The validated [can.signals] mapping, keyed by input name (the simulator's bus writer reads
// which message carries which counter and checksum from here: declared once, in the TOML).
py::dict can_signals(const PipelineConfig& cfg) {
  py::dict out;
  if (!cfg.can) return out;
  for (const auto& m : cfg.can->signals) {
    py::dict d;
    d["bus"] = cfg.can->buses[m.bus].name, d["message"] = m.message, d["signal"] = m.signal;
    d["unit_factor"] = m.unit_factor, d["gain"] = m.gain, d["bias"] = m.bias;
    d["counter"] = m.counter, d["checksum"] = m.checksum, d["checksum_kind"] = can::to_string(m.checksum_spec.kind);
    d["valid_signal"] = m.valid_signal;
    out[py::str(m.name)] = d;
  }
  return out;
}

}  // namespace

void bind_pipeline(py::module_& m) {
  py::class_<PipelineConfig, estimator::EstimatorConfig>(
      m, "PipelineConfig", "A validated configuration with its [can] section (what tyrefric.load_config returns).")
      .def_property_readonly("has_can", [](const PipelineConfig& c) { return c.can.has_value(); },
                             "True if the file has a [can] section (needed by tyrefric.replay).")
      .def_readonly("dbc_directory", &PipelineConfig::dbc_directory)
      .def("can_signals", &can_signals, "The [can.signals] mapping as validated: input -> bus, message, signal, ...")
      .def("__copy__", [](const PipelineConfig& c) { return PipelineConfig(c); })
      .def("__deepcopy__", [](const PipelineConfig& c, const py::dict&) { return PipelineConfig(c); }, py::arg("memo"))
      .def(py::pickle([](const PipelineConfig& c) { return py::make_tuple(c.document, c.source, c.dbc_directory); },
                      [](const py::tuple& t) {
                        if (t.size() != 3) throw std::invalid_argument("PipelineConfig: bad pickle state");
                        return pipeline::load_config_string(t[0].cast<std::string>(), t[1].cast<std::string>(),
                                                            t[2].cast<std::string>());
                      }));
  m.def("load_config", &pipeline::load_config, py::arg("path"), py::arg("dbc_directory") = "",
        "Read and validate a configuration file, [can] included (DBC names resolve in dbc_directory).");
  m.def("load_config_string", &pipeline::load_config_string, py::arg("text"), py::arg("source_name") = "<string>",
        py::arg("dbc_directory") = "", "Validate a configuration given as TOML text, [can] included.");
  m.def("replay_logs", &replay_logs, py::arg("config"), py::arg("paths"), py::arg("buses"),
        "candump logs through the C++ pipeline; buses[i] = configured bus of paths[i] or \"\" (by interface name).");
  m.def("run_frames", &run_frames, py::arg("config"), py::arg("t_ns"), py::arg("bus"), py::arg("bus_names"),
        py::arg("ids"), py::arg("extended"), py::arg("kind"), py::arg("fd"), py::arg("data"), py::arg("lengths"),
        "Frame arrays (e.g. from python-can messages) through the C++ pipeline.");
  m.def("can_buses", &can_buses, py::arg("config"), "[(bus name, interface)] of [can.buses], in bus-index order.");
  py::class_<FrameStream>(m, "FrameStream", "The pipeline fed frame by frame (streaming replay).")
      .def(py::init<const PipelineConfig&>(), py::arg("config"))
      .def("push", &FrameStream::push, py::arg("t_ns"), py::arg("bus"), py::arg("id"), py::arg("extended"),
           py::arg("kind"), py::arg("fd"), py::arg("data"),
           "Feed one frame (bus = configured bus index, -1 = none); returns the estimate rows it completed.")
      .def("finish", &FrameStream::finish, "Run the ticks up to the last time stamp; returns their rows.")
      .def("stats", &FrameStream::stats);
  std::vector<std::string> names;
  for (const auto& c : kOutputColumns) names.emplace_back(c.name);
  m.attr("OUTPUT_COLUMNS") = names;
}

}  // namespace tyrefric::bindings
