// Python bindings of tyrefric::can: DBC databases, the decoder over arrays of frames, and
// candump logs read (and decoded) in C++. Arrays in, arrays out; loops run without the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sys/mman.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bind.hpp"
#include "tyrefric/can/candump_log.hpp"
#include "tyrefric/can/checksum.hpp"
#include "tyrefric/can/dbc.hpp"
#include "tyrefric/can/decoder.hpp"
#include "tyrefric/can/signal_supervisor.hpp"

namespace py = pybind11;

namespace tyrefric::bindings {
namespace {

using can::Frame;
template <typename T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

py::list message_info(const can::Database& db) {
  py::list out;
  for (const auto& m : db.messages) {
    py::dict d;
    d["name"] = m.name;
    d["id"] = m.id;
    d["extended"] = m.extended;
    d["length"] = m.length;
    d["transmitter"] = m.transmitter;
    d["multiplexer"] = m.multiplexer;
    d["fd"] = m.fd;
    d["line"] = m.line;
    py::list signals;
    for (const auto& s : m.signals) {
      py::dict sd;
      sd["name"] = s.name;
      sd["start_bit"] = s.start_bit;
      sd["size"] = s.size;
      sd["byte_order"] = s.byte_order == can::ByteOrder::little_endian ? "little_endian" : "big_endian";
      sd["type"] = s.type == can::ValueType::unsigned_integer ? "unsigned"
                   : s.type == can::ValueType::signed_integer ? "signed"
                   : s.type == can::ValueType::float32        ? "float32"
                                                              : "float64";
      sd["factor"] = s.factor;
      sd["offset"] = s.offset;
      sd["minimum"] = s.minimum;
      sd["maximum"] = s.maximum;
      sd["unit"] = s.unit;
      sd["is_multiplexer"] = s.is_multiplexer;
      sd["multiplexer"] = s.multiplexer;
      py::list ids;
      for (const auto& r : s.multiplexer_ids) ids.append(py::make_tuple(r.first, r.last));
      sd["multiplexer_ids"] = ids;
      sd["overruns_message"] = s.overruns_message;
      py::dict choices;
      for (const auto& v : s.value_descriptions) choices[py::int_(v.value)] = v.text;
      sd["choices"] = choices;
      signals.append(sd);
    }
    d["signals"] = signals;
    out.append(d);
  }
  return out;
}

// Decodes n frames into values[n, max_signals] (NaN where a signal is absent).
py::dict decode_arrays(const can::Decoder& decoder, Array<std::uint32_t> ids, Array<std::uint8_t> extended,
                       Array<std::uint8_t> data, Array<std::uint8_t> lengths) {
  if (ids.ndim() != 1 || extended.ndim() != 1 || lengths.ndim() != 1 || data.ndim() != 2) {
    throw std::invalid_argument("decode_arrays: expected 1-D ids/extended/lengths and 2-D data");
  }
  const auto n = ids.shape(0);
  if (extended.shape(0) != n || lengths.shape(0) != n || data.shape(0) != n) {
    throw std::invalid_argument("decode_arrays: array lengths differ: ids has " + std::to_string(n) +
                                " rows, extended " + std::to_string(extended.shape(0)) + ", lengths " +
                                std::to_string(lengths.shape(0)) + ", data " + std::to_string(data.shape(0)));
  }
  const auto width = data.shape(1);
  if (width > can::kFdMaxLength) {
    throw std::invalid_argument("decode_arrays: data has " + std::to_string(width) + " columns, expected at most 64");
  }
  const auto k = static_cast<py::ssize_t>(std::max<std::size_t>(decoder.max_signal_count(), 1));
  Array<double> values({n, k});
  Array<std::int32_t> message({n});
  Array<std::uint8_t> status({n});
  auto v = values.mutable_unchecked<2>();
  auto msg = message.mutable_unchecked<1>();
  auto st = status.mutable_unchecked<1>();
  auto id = ids.unchecked<1>();
  auto ext = extended.unchecked<1>();
  auto len = lengths.unchecked<1>();
  auto bytes = data.unchecked<2>();
  {
    py::gil_scoped_release release;
    std::vector<double> vals(static_cast<std::size_t>(k));
    std::vector<std::uint8_t> present(static_cast<std::size_t>(k));
    Frame f;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (py::ssize_t i = 0; i < n; ++i) {
      f.id = id(i);
      f.extended = ext(i) != 0;
      f.length = static_cast<std::uint8_t>(std::min<int>(len(i), static_cast<int>(width)));
      f.data.fill(0);
      for (py::ssize_t b = 0; b < f.length; ++b) f.data[static_cast<std::size_t>(b)] = bytes(i, b);
      const auto r = decoder.decode(f, vals.data(), present.data());
      msg(i) = r.message;
      st(i) = static_cast<std::uint8_t>(r.status);
      const std::size_t count = decoder.signal_count(r.message);
      const bool decoded = r.status == can::DecodeStatus::ok || r.status == can::DecodeStatus::longer_than_defined ||
                           r.status == can::DecodeStatus::unknown_multiplexer ||
                           r.status == can::DecodeStatus::signal_beyond_frame;
      for (py::ssize_t j = 0; j < k; ++j) {
        v(i, j) = decoded && static_cast<std::size_t>(j) < count && present[static_cast<std::size_t>(j)] ? vals[static_cast<std::size_t>(j)] : nan;
      }
    }
  }
  py::dict out;
  out["message"] = message, out["status"] = status, out["values"] = values;
  return out;
}

py::dict stats_dict(const can::CandumpReader& reader) {
  const auto& s = reader.stats();
  py::dict d;
  d["lines"] = s.lines, d["frames"] = s.frames, d["error_frames"] = s.error_frames;
  d["dropcount_lines"] = s.dropcount_lines, d["kernel_drops"] = s.kernel_drops, d["bad_lines"] = s.bad_lines;
  d["time_reversals"] = s.time_reversals;
  py::list errors;
  for (const auto& e : reader.errors()) errors.append(py::make_tuple(e.line, can::to_string(e.status)));
  d["errors"] = errors;
  d["interfaces"] = reader.interfaces();
  return d;
}

// Output columns written in place while a log is read, then handed to NumPy without a
// copy (each array owns its malloc'd block). Sized from the file up front; if a log holds
// more lines than that, realloc grows them (for large blocks glibc moves pages, not bytes).
class ColumnSet {
 public:
  ColumnSet() = default;
  ColumnSet(const ColumnSet&) = delete;
  ColumnSet& operator=(const ColumnSet&) = delete;
  ~ColumnSet() {
    for (auto& c : columns_) std::free(c.data);
  }

  // A column of `width` elements of T per row; returns its index.
  template <class T>
  std::size_t add(std::size_t width = 1) {
    columns_.push_back({nullptr, sizeof(T) * width, width, py::dtype::of<T>()});
    return columns_.size() - 1;
  }

  std::size_t capacity() const noexcept { return capacity_; }

  // At least `rows` rows in every column (bad_alloc if the memory is not there).
  void reserve(std::size_t rows) {
    rows = std::max<std::size_t>(rows, 1);
    for (auto& c : columns_) {
      void* p = std::realloc(c.data, rows * c.row_bytes);
      if (!p) throw std::bad_alloc();
      c.data = p;
#ifdef MADV_HUGEPAGE
      // Fresh output pages: 2 MB pages fault 512 times less often than 4 kB ones.
      const std::size_t bytes = rows * c.row_bytes;
      if (bytes >= (std::size_t{8} << 20)) {
        const auto page = static_cast<std::uintptr_t>(4096);
        const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) & ~(page - 1);
        const auto stop = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(page - 1);
        if (stop > begin) madvise(reinterpret_cast<void*>(begin), stop - begin, MADV_HUGEPAGE);
      }
#endif
    }
    capacity_ = rows;
  }

  template <class T>
  T* data(std::size_t column) const noexcept {
    return static_cast<T*>(columns_[column].data);
  }

  // Column `column` as an array of `rows` rows ([rows] or [rows, width]); the array owns it.
  py::array release(std::size_t column, std::size_t rows) {
    Column& c = columns_[column];
    void* p = std::realloc(c.data, std::max<std::size_t>(rows, 1) * c.row_bytes);  // give back the rest
    if (p) c.data = p;
    py::capsule owner(c.data, [](void* q) { std::free(q); });
    c.data = nullptr;
    const auto n = static_cast<py::ssize_t>(rows);
    if (c.width == 1) return py::array(c.dtype, {n}, {}, owner.get_pointer(), owner);
    return py::array(c.dtype, {n, static_cast<py::ssize_t>(c.width)}, {}, owner.get_pointer(), owner);
  }

 private:
  struct Column {
    void* data;
    std::size_t row_bytes;
    std::size_t width;
    py::dtype dtype;
  };
  std::vector<Column> columns_;
  std::size_t capacity_ = 0;
};

// Rows to reserve for a log: its size over a typical line (a classic 8-byte frame line is
// 46 bytes), five times that for gzip. A guess, not a bound: the columns grow if needed.
std::size_t expected_frames(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return 4096;
  unsigned char magic[2] = {0, 0};
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    if (std::fread(magic, 1, 2, f) != 2) magic[0] = 0;
    std::fclose(f);
  }
  const bool gzip = magic[0] == 0x1F && magic[1] == 0x8B;
  return static_cast<std::size_t>(st.st_size) / 40 * (gzip ? 5 : 1) + 1024;
}

// Grows the columns when row `n` does not exist yet.
void ensure_row(ColumnSet& out, std::size_t n) {
  if (n >= out.capacity()) out.reserve(out.capacity() * 2);
}

// Whole log into frame arrays (data as [n, 64] bytes).
py::dict read_candump_frames(const std::string& path, bool strict) {
  can::CandumpReader reader(path, {strict, 1000});
  ColumnSet out;
  const std::size_t c_t = out.add<std::int64_t>(), c_id = out.add<std::uint32_t>(), c_bus = out.add<std::uint8_t>(),
                    c_ext = out.add<std::uint8_t>(), c_fd = out.add<std::uint8_t>(), c_flags = out.add<std::uint8_t>(),
                    c_kind = out.add<std::uint8_t>(), c_len = out.add<std::uint8_t>(), c_dlc = out.add<std::uint8_t>(),
                    c_data = out.add<std::uint8_t>(can::kFdMaxLength);
  out.reserve(expected_frames(path));
  std::size_t n = 0;
  {
    py::gil_scoped_release release;
    can::CandumpRecord r;
    while (reader.next(r)) {
      if (r.status != can::LineStatus::frame) continue;
      ensure_row(out, n);
      const Frame& f = r.frame;
      out.data<std::int64_t>(c_t)[n] = f.t_ns;
      out.data<std::uint32_t>(c_id)[n] = f.id;
      out.data<std::uint8_t>(c_bus)[n] = f.bus;
      out.data<std::uint8_t>(c_ext)[n] = f.extended;
      out.data<std::uint8_t>(c_fd)[n] = f.fd;
      out.data<std::uint8_t>(c_flags)[n] = f.fd_flags;
      out.data<std::uint8_t>(c_kind)[n] = static_cast<std::uint8_t>(f.kind);
      out.data<std::uint8_t>(c_len)[n] = f.length;
      out.data<std::uint8_t>(c_dlc)[n] = f.raw_dlc;
      std::memcpy(out.data<std::uint8_t>(c_data) + n * can::kFdMaxLength, f.data.data(), can::kFdMaxLength);
      ++n;
    }
  }
  py::dict d;
  d["t_ns"] = out.release(c_t, n), d["id"] = out.release(c_id, n), d["bus"] = out.release(c_bus, n);
  d["extended"] = out.release(c_ext, n), d["fd"] = out.release(c_fd, n), d["fd_flags"] = out.release(c_flags, n);
  d["kind"] = out.release(c_kind, n), d["length"] = out.release(c_len, n), d["raw_dlc"] = out.release(c_dlc, n);
  d["data"] = out.release(c_data, n);
  d["stats"] = stats_dict(reader);
  return d;
}

// Frames the decoder skips (nothing decoded), by reason.
struct Skipped {
  std::uint64_t unknown_id = 0, not_data_frame = 0, too_short = 0;

  // True for a frame that is kept (decoded, perhaps in part); counts the others.
  bool keep(can::DecodeStatus status) noexcept {
    switch (status) {
      case can::DecodeStatus::unknown_id: ++unknown_id; return false;
      case can::DecodeStatus::not_data_frame: ++not_data_frame; return false;
      case can::DecodeStatus::too_short: ++too_short; return false;
      default: return true;
    }
  }

  void into(py::dict& stats) const {
    stats["unknown_id"] = unknown_id, stats["not_data_frame"] = not_data_frame, stats["too_short"] = too_short;
  }
};

// Read and decode in one pass; only frames the database knows are returned. With
// `columns`, the values come as one float64 array per signal of the database (in message
// and signal order, NaN in the rows of other messages: the DataFrame's columns) instead of
// values[n, max_signals] in the frame's own signal order.
py::dict read_candump_decoded(const std::string& path, const can::Decoder& decoder, bool strict, bool columns) {
  const std::size_t k = std::max<std::size_t>(decoder.max_signal_count(), 1);
  const auto& messages = decoder.database().messages;
  std::vector<std::size_t> first_column(messages.size() + 1, 0);
  for (std::size_t m = 0; m < messages.size(); ++m) first_column[m + 1] = first_column[m] + messages[m].signals.size();
  const std::size_t total = first_column.back();
  can::CandumpReader reader(path, {strict, 1000});
  ColumnSet out;
  const std::size_t c_t = out.add<std::int64_t>(), c_bus = out.add<std::uint8_t>(), c_status = out.add<std::uint8_t>(),
                    c_msg = out.add<std::int32_t>();
  const std::size_t c_values = columns ? 0 : out.add<double>(k);
  std::size_t c_first = 0;
  for (std::size_t j = 0; columns && j < total; ++j) {
    const std::size_t c = out.add<double>();
    if (j == 0) c_first = c;
  }
  out.reserve(expected_frames(path));
  std::size_t n = 0;
  Skipped skipped;
  {
    py::gil_scoped_release release;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> vals(k);
    std::vector<std::uint8_t> present(k);
    std::vector<double*> cols(total);
    std::int64_t* t = nullptr;
    std::uint8_t *bus = nullptr, *status = nullptr;
    std::int32_t* message = nullptr;
    double* values = nullptr;
    auto locate = [&] {  // the columns' addresses after (re)allocation
      t = out.data<std::int64_t>(c_t), bus = out.data<std::uint8_t>(c_bus);
      status = out.data<std::uint8_t>(c_status), message = out.data<std::int32_t>(c_msg);
      if (!columns) values = out.data<double>(c_values);
      for (std::size_t j = 0; columns && j < total; ++j) cols[j] = out.data<double>(c_first + j);
    };
    locate();
    can::CandumpRecord r;
    while (reader.next(r)) {
      if (r.status != can::LineStatus::frame) continue;
      if (n >= out.capacity()) {
        out.reserve(out.capacity() * 2);
        locate();
      }
      // Rows: decode straight into the row (a skipped frame's row is written over).
      double* row = columns ? vals.data() : values + n * k;
      const auto d = decoder.decode(r.frame, row, present.data());
      if (!skipped.keep(d.status)) continue;
      t[n] = r.frame.t_ns;
      bus[n] = r.frame.bus;
      status[n] = static_cast<std::uint8_t>(d.status);
      message[n] = d.message;
      const std::size_t count = decoder.signal_count(d.message);
      if (columns) {
        const std::size_t first = first_column[static_cast<std::size_t>(d.message)];
        for (std::size_t j = 0; j < first; ++j) cols[j][n] = nan;
        for (std::size_t j = 0; j < count; ++j) cols[first + j][n] = present[j] ? vals[j] : nan;
        for (std::size_t j = first + count; j < total; ++j) cols[j][n] = nan;
      } else {
        for (std::size_t j = 0; j < count; ++j) {
          if (!present[j]) row[j] = nan;
        }
        for (std::size_t j = count; j < k; ++j) row[j] = nan;
      }
      ++n;
    }
  }
  py::dict result;
  result["t_ns"] = out.release(c_t, n), result["bus"] = out.release(c_bus, n);
  result["status"] = out.release(c_status, n), result["message"] = out.release(c_msg, n);
  if (columns) {
    py::list values;
    for (std::size_t j = 0; j < total; ++j) values.append(out.release(c_first + j, n));
    result["columns"] = values;
  } else {
    result["values"] = out.release(c_values, n);
  }
  auto stats = stats_dict(reader);
  skipped.into(stats);
  result["stats"] = stats;
  return result;
}

// Writes frame arrays as a candump log (interface names by bus index).
void write_candump(const std::string& path, Array<std::int64_t> t_ns, Array<std::uint8_t> bus,
                   Array<std::uint32_t> ids, Array<std::uint8_t> extended, Array<std::uint8_t> data,
                   Array<std::uint8_t> lengths, const std::vector<std::string>& interfaces) {
  const auto n = ids.shape(0);
  if (t_ns.shape(0) != n || bus.shape(0) != n || extended.shape(0) != n || lengths.shape(0) != n ||
      data.ndim() != 2 || data.shape(0) != n) {
    throw std::invalid_argument("write_candump: array lengths differ");
  }
  unsigned width = 0;
  for (const auto& s : interfaces) width = std::max<unsigned>(width, static_cast<unsigned>(s.size()));
  can::CandumpWriter writer(path);
  auto t = t_ns.unchecked<1>();
  auto b = bus.unchecked<1>();
  auto id = ids.unchecked<1>();
  auto ext = extended.unchecked<1>();
  auto len = lengths.unchecked<1>();
  auto bytes = data.unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    if (b(i) >= interfaces.size()) throw std::invalid_argument("write_candump: bus index " + std::to_string(b(i)) + " has no interface name");
    Frame f;
    f.t_ns = t(i), f.id = id(i), f.extended = ext(i) != 0;
    f.length = len(i);
    if (f.length > 8) f.fd = true;
    for (py::ssize_t k = 0; k < f.length && k < data.shape(1); ++k) f.data[static_cast<std::size_t>(k)] = bytes(i, k);
    if (!writer.write(f, interfaces[b(i)], width)) {
      throw std::invalid_argument("write_candump: row " + std::to_string(i) + " cannot be written (id " + std::to_string(f.id) +
                                  ", length " + std::to_string(f.length) + ", t_ns " + std::to_string(f.t_ns) + ")");
    }
  }
  writer.close();
}

// The checksum byte a sender puts into `checksum_byte` (the one C++ implementation, so that a
// Python bus writer and the supervisor agree).
int expected_checksum(const std::string& kind, const py::bytes& payload, std::size_t checksum_byte, unsigned counter,
                      unsigned data_id, const std::string& data_id_mode, const std::vector<unsigned>& data_id_list) {
  can::ChecksumSpec spec;
  const std::string data = payload;
  bool known = false;
  for (auto k : {can::ChecksumKind::xor8, can::ChecksumKind::crc8_sae_j1850, can::ChecksumKind::autosar_e2e_p1,
                 can::ChecksumKind::autosar_e2e_p2}) {
    if (kind == can::to_string(k)) spec.kind = k, known = true;
  }
  if (!known) throw std::invalid_argument("checksum kind: expected xor8, crc8_sae_j1850, autosar_e2e_p1 or autosar_e2e_p2, got '" + kind + "'");
  if (checksum_byte >= data.size()) throw std::invalid_argument("checksum_byte " + std::to_string(checksum_byte) + " is outside the payload");
  if (data_id > 0xFFFF) throw std::invalid_argument("data_id: expected 0..65535");
  spec.data_id = static_cast<std::uint16_t>(data_id);
  if (data_id_mode == "both") spec.data_id_mode = can::E2eDataIdMode::both;
  else if (data_id_mode == "alternating") spec.data_id_mode = can::E2eDataIdMode::alternating;
  else if (data_id_mode == "low") spec.data_id_mode = can::E2eDataIdMode::low;
  else if (data_id_mode == "nibble") spec.data_id_mode = can::E2eDataIdMode::nibble;
  else throw std::invalid_argument("data_id_mode: expected both, alternating, low or nibble, got '" + data_id_mode + "'");
  if (spec.kind == can::ChecksumKind::autosar_e2e_p2 && data_id_list.size() != 16) {
    throw std::invalid_argument("data_id_list: expected 16 Data IDs for autosar_e2e_p2, got " + std::to_string(data_id_list.size()));
  }
  for (std::size_t k = 0; k < data_id_list.size() && k < 16; ++k) spec.data_id_list[k] = static_cast<std::uint8_t>(data_id_list[k]);
  return can::expected_checksum(spec, reinterpret_cast<const std::uint8_t*>(data.data()), data.size(), checksum_byte,
                                static_cast<std::uint8_t>(counter));
}

}  // namespace

void bind_can(py::module_& m) {
  py::register_exception<can::CandumpParseError>(m, "CandumpParseError", PyExc_ValueError);
  py::enum_<can::DecodeStatus>(m, "DecodeStatus")
      .value("ok", can::DecodeStatus::ok)
      .value("unknown_id", can::DecodeStatus::unknown_id)
      .value("too_short", can::DecodeStatus::too_short)
      .value("not_data_frame", can::DecodeStatus::not_data_frame)
      .value("longer_than_defined", can::DecodeStatus::longer_than_defined)
      .value("unknown_multiplexer", can::DecodeStatus::unknown_multiplexer)
      .value("signal_beyond_frame", can::DecodeStatus::signal_beyond_frame);
  py::class_<can::Database>(m, "Database")
      .def_static("load", [](const std::string& path, bool strict) { return can::load_dbc(path, {strict}); },
                  py::arg("path"), py::arg("strict") = true)
      .def_static("parse",
                  [](const py::object& text, const std::string& name, bool strict) {
                    // str is UTF-8 already; bytes go through the same UTF-8 / cp1252 rule as files.
                    const std::string raw = py::isinstance<py::bytes>(text) ? text.cast<std::string>()
                                                                            : py::str(text).cast<std::string>();
                    return can::parse_dbc(raw, name, {strict});
                  },
                  py::arg("text"), py::arg("source_name") = "<dbc>", py::arg("strict") = true)
      .def_readonly("source", &can::Database::source)
      .def_property_readonly("report",
                             [](const can::Database& db) {
                               py::list out;
                               for (const auto& n : db.report) out.append(py::make_tuple(n.line, can::to_string(n.kind), n.text));
                               return out;
                             })
      .def("messages", &message_info);
  py::class_<can::Decoder>(m, "Decoder")
      .def(py::init<const can::Database&>(), py::arg("database"))
      .def("find", &can::Decoder::find, py::arg("id"), py::arg("extended") = false)
      .def_property_readonly("max_signal_count", &can::Decoder::max_signal_count)
      .def("decode_arrays", &decode_arrays, py::arg("ids"), py::arg("extended"), py::arg("data"), py::arg("lengths"));
  m.def("expected_checksum", &expected_checksum, py::arg("kind"), py::arg("payload"), py::arg("checksum_byte"),
        py::arg("counter") = 0, py::arg("data_id") = 0, py::arg("data_id_mode") = "both",
        py::arg("data_id_list") = std::vector<unsigned>{});
  m.def(
      "compute_checksum",
      [](const std::string& kind, const py::bytes& payload, std::size_t skip_byte) {
        const std::string data = payload;
        for (auto k : {can::ChecksumKind::none, can::ChecksumKind::xor8, can::ChecksumKind::crc8_sae_j1850}) {
          if (kind == can::to_string(k)) {
            return static_cast<int>(can::compute_checksum(k, reinterpret_cast<const std::uint8_t*>(data.data()),
                                                          data.size(), skip_byte));
          }
        }
        throw std::invalid_argument("checksum_kind: expected none, xor8 or crc8_sae_j1850, got '" + kind + "'");
      },
      py::arg("kind"), py::arg("payload"), py::arg("skip_byte"),
      "The supervisor's checksum of payload without byte skip_byte (the checksum's own byte).");
  m.def("read_candump_frames", &read_candump_frames, py::arg("path"), py::arg("strict") = false);
  m.def("read_candump_decoded", &read_candump_decoded, py::arg("path"), py::arg("decoder"), py::arg("strict") = false,
        py::arg("columns") = false,
        "Read and decode a candump log in one pass: t_ns, bus, status, message and values[n, max_signals] "
        "(NaN where absent), or with columns=True one float64 array per signal of the database in 'columns'.");
  m.def("write_candump", &write_candump, py::arg("path"), py::arg("t_ns"), py::arg("bus"), py::arg("ids"),
        py::arg("extended"), py::arg("data"), py::arg("lengths"), py::arg("interfaces"));
}

}  // namespace tyrefric::bindings
