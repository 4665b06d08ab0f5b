#include "tyrefric/pipeline/estimate_output.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace tyrefric::pipeline {
namespace {

using estimator::FrictionState;
using estimator::kOutputColumns;

const can::Signal& find_signal(const can::Database& db, int message, const std::string& name, int& index) {
  const auto& m = db.messages[static_cast<std::size_t>(message)];
  for (std::size_t i = 0; i < m.signals.size(); ++i) {
    if (m.signals[i].name == name) {
      index = static_cast<int>(i);
      return m.signals[i];
    }
  }
  throw std::invalid_argument(db.source + ": message " + m.name + " has no signal " + name +
                              " (expected the bundled estimator_output.dbc)");
}

// A signal that carries bits (flags, counter) must be unsigned, unscaled and `width` wide
// (0 = any width up to 32).
void require_bits(const can::Database& db, const can::Signal& s, unsigned width) {
  const bool ok = s.type == can::ValueType::unsigned_integer && s.factor == 1.0 && s.offset == 0.0 &&
                  (width == 0 ? s.size <= 32 : s.size == width);
  if (!ok) {
    throw std::invalid_argument(db.source + ": signal " + s.name + ": expected an unsigned, unscaled " +
                                (width == 0 ? std::string("field of at most 32") : std::to_string(width)) +
                                " bit(s), got " + std::to_string(s.size) + " bits, factor " + std::to_string(s.factor));
  }
}

}  // namespace

bool CsvEstimateWriter::write_header() noexcept {
  for (std::size_t i = 0; i < estimator::kOutputColumnCount; ++i) {
    if (std::fputs(kOutputColumns[i].name, out_) < 0) return false;
    if (std::fputc(i + 1 < estimator::kOutputColumnCount ? ',' : '\n', out_) == EOF) return false;
  }
  return true;
}

bool CsvEstimateWriter::write(const FrictionState& state) noexcept {
  char* p = line_;
  char* const end = line_ + sizeof(line_);
  for (std::size_t i = 0; i < estimator::kOutputColumnCount; ++i) {
    const auto& c = kOutputColumns[i];
    std::uint64_t bits = 0;
    double value = 0.0;
    if (c.kind == estimator::ColumnKind::flags) {
      bits = c.flags(state);
    } else {
      value = c.value(state);
      std::memcpy(&bits, &value, sizeof bits);
    }
    LastText& last = last_[i];
    if (last.size == 0 || last.bits != bits) {
      // The shortest text that reads back as the same double (std::to_chars guarantees the
      // round trip): what "%.17g" gave once parsed, at a fraction of snprintf's cost.
      char* const text_end = last.text + sizeof last.text;
      const auto r = c.kind == estimator::ColumnKind::flags
                         ? std::to_chars(last.text, text_end, static_cast<std::uint32_t>(bits))
                         : std::to_chars(last.text, text_end, value);
      if (r.ec != std::errc()) return false;
      last.bits = bits;
      last.size = static_cast<std::uint8_t>(r.ptr - last.text);
    }
    if (static_cast<std::size_t>(end - p) <= last.size) return false;
    std::memcpy(p, last.text, last.size);
    p += last.size;
    *p++ = i + 1 < estimator::kOutputColumnCount ? ',' : '\n';
  }
  const auto n = static_cast<std::size_t>(p - line_);
  return std::fwrite(line_, 1, n, out_) == n;
}

EstimateFrameEncoder::EstimateFrameEncoder(const can::Database& output_dbc, std::uint32_t fault_flags)
    : decoder_(output_dbc), fault_flags_(fault_flags) {
  const char* names[2] = {"Estimate_FL", "Estimate_FR"};
  const char* prefix[2] = {"FL_", "FR_"};
  const estimator::Wheel side[2] = {estimator::Wheel::fl, estimator::Wheel::fr};
  for (int w = 0; w < 2; ++w) {
    const can::Message* m = output_dbc.find(std::string_view(names[w]));
    if (!m) throw std::invalid_argument(output_dbc.source + ": no message " + names[w] + " (expected the bundled estimator_output.dbc)");
    Wheel& wh = wheels_[w];
    wh.message = static_cast<int>(m - output_dbc.messages.data());
    wh.count = m->signals.size();
    if (wh.count > 64) throw std::invalid_argument(output_dbc.source + ": too many signals in " + names[w]);
    const std::string p = prefix[w];
    for (const auto& c : kOutputColumns) {
      if (c.wheel != side[w] || c.can_signal == nullptr) continue;
      if (wh.value_count == kMaxValues) throw std::invalid_argument("estimate output: too many transmitted columns");
      find_signal(output_dbc, wh.message, p + c.can_signal, wh.value_signal[wh.value_count]);
      wh.value_column[wh.value_count++] = &c;
    }
    require_bits(output_dbc, find_signal(output_dbc, wh.message, p + "Flags", wh.flags), kBusFlagBits);
    require_bits(output_dbc, find_signal(output_dbc, wh.message, p + "Valid", wh.valid), 1);
    require_bits(output_dbc, find_signal(output_dbc, wh.message, p + "Fault", wh.fault), 1);
    const can::Signal& counter = find_signal(output_dbc, wh.message, p + "Counter", wh.counter);
    require_bits(output_dbc, counter, 0);
    counter_mask_ = counter.size >= 32 ? 0xFFFFFFFFu : (1u << counter.size) - 1u;
  }
}

std::size_t EstimateFrameEncoder::encode(const FrictionState& state, std::int64_t t_ns, can::Frame* out) noexcept {
  if (started_ && t_ns < next_ns_) return 0;
  started_ = true;
  next_ns_ = t_ns + kPeriodNs;
  const std::uint32_t masks[2] = {state.fl.flags, state.fr.flags};
  constexpr std::uint32_t kBusFlags = (1u << kBusFlagBits) - 1u;
  for (int w = 0; w < 2; ++w) {
    const Wheel& wh = wheels_[w];
    for (std::size_t i = 0; i < wh.count; ++i) values_[i] = 0.0;
    // The encoder rounds to the raw step and saturates at the raw range (e.g. 1.5 s).
    for (std::size_t i = 0; i < wh.value_count; ++i) values_[wh.value_signal[i]] = wh.value_column[i]->value(state);
    const std::uint32_t mask = masks[w];
    values_[wh.flags] = static_cast<double>(mask & kBusFlags);
    values_[wh.valid] = estimator::has(mask, estimator::Flag::estimate_invalid) ? 0.0 : 1.0;
    values_[wh.fault] = (mask & fault_flags_) != 0 ? 1.0 : 0.0;
    values_[wh.counter] = static_cast<double>(counter_);
    can::Frame& f = out[w];
    f = can::Frame{};
    f.t_ns = t_ns;
    decoder_.encode(wh.message, values_, f);
  }
  counter_ = (counter_ + 1) & counter_mask_;
  return 2;
}

std::string installed_output_dbc_path() {
#ifdef TYREFRIC_INSTALL_DATADIR
  return std::string(TYREFRIC_INSTALL_DATADIR) + "/dbc/estimator_output.dbc";
#else
  return "estimator_output.dbc";
#endif
}

}  // namespace tyrefric::pipeline
