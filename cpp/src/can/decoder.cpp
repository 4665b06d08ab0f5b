// Decoding plan and the allocation-free per-frame decode.
#include "tyrefric/can/decoder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "detail/bit_layout.hpp"

namespace tyrefric::can {

struct Decoder::SignalPlan {
  detail::BitLayout layout;
  detail::WordLayout word;     // the same field as one word (messages with word_path)
  unsigned size = 0;
  ValueType type = ValueType::unsigned_integer;
  double factor = 1.0;
  double offset = 0.0;
  int parent = -1;             // local index of the multiplexer that selects this signal, -1 = none
  bool is_multiplexer = false;
  bool reachable = true;       // false: selected by a signal that is not a multiplexer, or a cycle
  unsigned need = 0;           // payload bytes the signal needs (> message length: lenient overrun)
  unsigned ids_first = 0, ids_count = 0;  // ranges_ selecting this signal
  unsigned sel_first = 0, sel_count = 0;  // multiplexers: ranges_ of the values that select anything
};

namespace {

std::uint32_t make_key(std::uint32_t id, bool extended) noexcept {
  return id | (extended ? 0x80000000u : 0u);
}

std::int64_t sign_extend(std::uint64_t raw, unsigned size) noexcept {
  if (size >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = 1ull << (size - 1);
  return static_cast<std::int64_t>((raw ^ sign) - sign);
}

}  // namespace

const char* to_string(DecodeStatus status) noexcept {
  switch (status) {
    case DecodeStatus::ok: return "ok";
    case DecodeStatus::unknown_id: return "unknown id";
    case DecodeStatus::too_short: return "frame shorter than the message";
    case DecodeStatus::not_data_frame: return "not a data frame";
    case DecodeStatus::longer_than_defined: return "frame longer than the message";
    case DecodeStatus::unknown_multiplexer: return "unknown multiplexer value";
    case DecodeStatus::signal_beyond_frame: return "signal beyond the frame";
  }
  return "unknown";
}

Decoder::Decoder(const Database& database) : database_(database) {
  for (const auto& m : database_.messages) {
    MessagePlan mp;
    mp.key = make_key(m.id, m.extended);
    mp.first_signal = static_cast<unsigned>(signals_.size());
    mp.signal_count = static_cast<unsigned>(m.signals.size());
    mp.length = m.length;
    mp.multiplexer = m.multiplexer;
    mp.first_order = static_cast<unsigned>(order_.size());
    for (std::size_t k = 0; k < m.signals.size(); ++k) {
      const Signal& s = m.signals[k];
      SignalPlan sp;
      // Lenient-mode signals that overrun the message are laid out in the 64-byte frame
      // and decoded only from frames that are long enough.
      if (!detail::make_layout(s.start_bit, s.size, s.byte_order, s.overruns_message ? kFdMaxLength : m.length, sp.layout)) {
        throw std::invalid_argument("message '" + m.name + "', signal '" + s.name + "': does not fit " +
                                    std::to_string(m.length) + " bytes");
      }
      sp.need = sp.layout.last_byte + 1u;
      if (!detail::make_word_layout(s.start_bit, s.size, s.byte_order, sp.word)) mp.word_path = false;
      if (s.type == ValueType::float32 || s.type == ValueType::float64) mp.word_path = false;
      sp.size = s.size;
      sp.type = s.type;
      sp.factor = s.factor;
      sp.offset = s.offset;
      sp.is_multiplexer = s.is_multiplexer;
      if (s.multiplexer >= static_cast<int>(m.signals.size())) {
        throw std::invalid_argument("message '" + m.name + "', signal '" + s.name + "': multiplexer index out of range");
      }
      sp.parent = s.multiplexer;
      sp.reachable = s.multiplexer < 0 || m.signals[static_cast<std::size_t>(s.multiplexer)].is_multiplexer;
      sp.ids_first = static_cast<unsigned>(ranges_.size());
      ranges_.insert(ranges_.end(), s.multiplexer_ids.begin(), s.multiplexer_ids.end());
      sp.ids_count = static_cast<unsigned>(s.multiplexer_ids.size());
      if (s.is_multiplexer) {
        // The values that select something: children's ids and VAL_ keys (as cantools).
        std::vector<MultiplexerRange> sel;
        for (const auto& c : m.signals) {
          if (c.multiplexer == static_cast<int>(k)) sel.insert(sel.end(), c.multiplexer_ids.begin(), c.multiplexer_ids.end());
        }
        for (const auto& d : s.value_descriptions) sel.push_back({d.value, d.value});
        sp.sel_first = static_cast<unsigned>(ranges_.size());
        ranges_.insert(ranges_.end(), sel.begin(), sel.end());
        sp.sel_count = static_cast<unsigned>(sel.size());
      }
      signals_.push_back(sp);
    }
    // Evaluation order: a signal after the multiplexer that selects it; cycles are unreachable.
    const std::size_t n = m.signals.size();
    std::vector<char> placed(n, 0);
    for (std::size_t pass = 0, done = 0; pass <= n && done < n; ++pass) {
      for (std::size_t k = 0; k < n; ++k) {
        const int parent = m.signals[k].multiplexer;
        if (placed[k] || (parent >= 0 && !placed[static_cast<std::size_t>(parent)])) continue;
        placed[k] = 1, ++done;
        order_.push_back(static_cast<unsigned>(k));
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (!placed[k]) {
        signals_[mp.first_signal + k].reachable = false;
        order_.push_back(static_cast<unsigned>(k));
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      const SignalPlan& sp = signals_[mp.first_signal + k];
      if (sp.parent >= 0 || sp.is_multiplexer || !sp.reachable || sp.need > mp.length) mp.word_path = false;
    }
    if (mp.length > 8) mp.word_path = false;
    max_signals_ = std::max<std::size_t>(max_signals_, m.signals.size());
    messages_.push_back(mp);
  }
  std::vector<int> order(messages_.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return messages_[a].key < messages_[b].key; });
  for (int i : order) {
    if (!sorted_keys_.empty() && sorted_keys_.back() == messages_[i].key) {
      throw std::invalid_argument("database '" + database_.source + "': duplicate message id " +
                                  std::to_string(database_.messages[i].id));
    }
    sorted_keys_.push_back(messages_[i].key);
    sorted_index_.push_back(i);
  }
  standard_index_.assign(kStandardIdMask + 1, -1);
  for (std::size_t i = 0; i < messages_.size(); ++i) {
    const auto& m = database_.messages[i];
    if (!m.extended && m.id <= kStandardIdMask) standard_index_[m.id] = static_cast<int>(i);
  }
}

Decoder::~Decoder() = default;
Decoder::Decoder(const Decoder&) = default;
Decoder::Decoder(Decoder&&) noexcept = default;

int Decoder::find(std::uint32_t id, bool extended) const noexcept {
  if (!extended && id <= kStandardIdMask) return standard_index_[id];
  const auto key = make_key(id, extended);
  const auto it = std::lower_bound(sorted_keys_.begin(), sorted_keys_.end(), key);
  if (it == sorted_keys_.end() || *it != key) return -1;
  return sorted_index_[static_cast<std::size_t>(it - sorted_keys_.begin())];
}

std::size_t Decoder::signal_count(int message) const noexcept {
  if (message < 0 || static_cast<std::size_t>(message) >= messages_.size()) return 0;
  return messages_[static_cast<std::size_t>(message)].signal_count;
}

namespace {

double physical(const detail::BitLayout& layout, unsigned size, ValueType type, double factor, double offset,
                const std::uint8_t* data, std::int64_t* raw_out) noexcept {
  const std::uint64_t raw = detail::extract(layout, data);
  switch (type) {
    case ValueType::unsigned_integer:
      if (raw_out) *raw_out = static_cast<std::int64_t>(raw);
      return static_cast<double>(raw) * factor + offset;
    case ValueType::signed_integer: {
      const std::int64_t v = sign_extend(raw, size);
      if (raw_out) *raw_out = v;
      return static_cast<double>(v) * factor + offset;
    }
    case ValueType::float32: {
      const auto bits = static_cast<std::uint32_t>(raw);
      float f;
      std::memcpy(&f, &bits, sizeof f);
      if (raw_out) *raw_out = static_cast<std::int64_t>(raw);
      return static_cast<double>(f) * factor + offset;
    }
    case ValueType::float64: {
      double d;
      std::memcpy(&d, &raw, sizeof d);
      if (raw_out) *raw_out = static_cast<std::int64_t>(raw);
      return d * factor + offset;
    }
  }
  return 0.0;
}

}  // namespace

namespace {

bool in_ranges(const MultiplexerRange* r, unsigned count, std::int64_t v) noexcept {
  for (unsigned k = 0; k < count; ++k) {
    if (v >= r[k].first && v <= r[k].last) return true;
  }
  return false;
}

}  // namespace

DecodeResult Decoder::decode(const Frame& frame, double* values, std::uint8_t* present) const noexcept {
  DecodeResult r;
  if (frame.kind != FrameKind::data) {
    r.status = DecodeStatus::not_data_frame;
    return r;
  }
  r.message = find(frame.id, frame.extended);
  if (r.message < 0) return r;
  const MessagePlan& mp = messages_[static_cast<std::size_t>(r.message)];
  if (frame.length < mp.length) {
    r.status = DecodeStatus::too_short;
    return r;
  }
  r.status = frame.length > mp.length ? DecodeStatus::longer_than_defined : DecodeStatus::ok;
  const SignalPlan* sp = signals_.data() + mp.first_signal;
  if (mp.word_path) {
    // Every signal within bytes 0..7, none multiplexed: each one shift and mask of a word,
    // the same raw integers as the byte segments give.
    const std::uint64_t le = detail::load_le_word(frame.data.data());
    const std::uint64_t be = detail::load_be_word(frame.data.data());
    for (unsigned i = 0; i < mp.signal_count; ++i) {
      const SignalPlan& s = sp[i];
      const std::uint64_t raw = detail::extract_word(s.word, le, be);
      const double v = s.type == ValueType::signed_integer ? static_cast<double>(sign_extend(raw, s.size))
                                                           : static_cast<double>(raw);
      values[i] = v * s.factor + s.offset;
      present[i] = 1;
    }
    return r;
  }
  const unsigned* order = order_.data() + mp.first_order;
  const std::uint8_t* data = frame.data.data();
  bool unknown_mux = false, beyond = false;
  for (unsigned k = 0; k < mp.signal_count; ++k) {
    const unsigned i = order[k];
    const SignalPlan& s = sp[i];
    bool on = s.reachable;
    if (on && s.parent >= 0) {
      const auto parent = static_cast<unsigned>(s.parent);
      std::int64_t mux = 0;
      if (present[parent]) {
        const SignalPlan& m = sp[parent];
        physical(m.layout, m.size, m.type, m.factor, m.offset, data, &mux);
      }
      on = present[parent] && in_ranges(ranges_.data() + s.ids_first, s.ids_count, mux);
    }
    if (on && s.need > frame.length) {
      on = false;
      beyond = true;
    }
    if (!on) {
      values[i] = 0.0;
      present[i] = 0;
      continue;
    }
    std::int64_t raw = 0;
    values[i] = physical(s.layout, s.size, s.type, s.factor, s.offset, data, &raw);
    present[i] = 1;
    if (s.is_multiplexer && s.sel_count > 0 && !in_ranges(ranges_.data() + s.sel_first, s.sel_count, raw)) unknown_mux = true;
  }
  if (unknown_mux) {
    r.status = DecodeStatus::unknown_multiplexer;
  } else if (beyond) {
    r.status = DecodeStatus::signal_beyond_frame;
  }
  return r;
}

bool Decoder::raw_value(int message, std::size_t signal, const Frame& frame, std::int64_t& raw) const noexcept {
  if (message < 0 || static_cast<std::size_t>(message) >= messages_.size()) return false;
  const MessagePlan& mp = messages_[static_cast<std::size_t>(message)];
  if (signal >= mp.signal_count || frame.length < mp.length) return false;
  const SignalPlan& s = signals_[mp.first_signal + signal];
  physical(s.layout, s.size, s.type, s.factor, s.offset, frame.data.data(), &raw);
  return true;
}

bool Decoder::encode(int message, const double* values, Frame& frame) const noexcept {
  if (message < 0 || static_cast<std::size_t>(message) >= messages_.size()) return false;
  const MessagePlan& mp = messages_[static_cast<std::size_t>(message)];
  const auto& m = database_.messages[static_cast<std::size_t>(message)];
  frame.kind = FrameKind::data;
  frame.id = m.id;
  frame.extended = m.extended;
  frame.fd = mp.length > 8 || m.fd;
  frame.length = static_cast<std::uint8_t>(mp.length);
  frame.data.fill(0);
  const SignalPlan* sp = signals_.data() + mp.first_signal;
  const unsigned* order = order_.data() + mp.first_order;
  for (unsigned k = 0; k < mp.signal_count; ++k) {
    const unsigned i = order[k];
    const SignalPlan& s = sp[i];
    // Selected like decode() selects, from the multiplexer raw value already written.
    if (!s.reachable || s.need > mp.length) continue;
    if (s.parent >= 0) {
      std::int64_t mux = 0;
      const SignalPlan& p = sp[s.parent];
      if (p.need > mp.length) continue;
      physical(p.layout, p.size, p.type, p.factor, p.offset, frame.data.data(), &mux);
      if (!in_ranges(ranges_.data() + s.ids_first, s.ids_count, mux)) continue;
    }
    const double v = values[i];
    if (!std::isfinite(v)) return false;
    std::uint64_t raw = 0;
    if (s.type == ValueType::float32) {
      const float f = static_cast<float>((v - s.offset) / s.factor);
      std::uint32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      raw = bits;
    } else if (s.type == ValueType::float64) {
      const double d = (v - s.offset) / s.factor;
      std::memcpy(&raw, &d, sizeof raw);
    } else {
      double scaled = std::nearbyint((v - s.offset) / s.factor);
      if (s.type == ValueType::signed_integer) {
        const double lo = -std::ldexp(1.0, static_cast<int>(s.size) - 1);
        const double hi = std::ldexp(1.0, static_cast<int>(s.size) - 1) - 1.0;
        scaled = std::min(std::max(scaled, lo), hi);
        raw = scaled >= 9223372036854775807.0 ? static_cast<std::uint64_t>(INT64_MAX)
                                                    : static_cast<std::uint64_t>(static_cast<std::int64_t>(scaled));
      } else {
        const double hi = std::ldexp(1.0, static_cast<int>(s.size)) - 1.0;
        scaled = std::min(std::max(scaled, 0.0), hi);
        raw = scaled >= 18446744073709549568.0 ? ~0ull : static_cast<std::uint64_t>(scaled);
      }
      if (s.size < 64) raw &= (1ull << s.size) - 1;
    }
    detail::insert(s.layout, raw, frame.data.data());
  }
  return true;
}

}  // namespace tyrefric::can
