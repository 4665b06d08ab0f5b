#pragma once
// Frames → physical signal values for the messages of a Database. The constructor
// precomputes a plan per message (id lookup table, per-signal bit segments, scaling,
// multiplexing); decode() is noexcept and allocates nothing. Values follow the DBC
// (physical = raw·factor + offset, in the DBC's unit); unit conversion to SI happens in
// can/signal_supervisor.hpp. Not an encoder of arbitrary messages (see encode()).
#include <cstdint>
#include <string>
#include <vector>

#include "tyrefric/can/dbc.hpp"
#include "tyrefric/can/frame.hpp"

namespace tyrefric::can {

// Numbering is stable (crosses into Python).
enum class DecodeStatus : std::uint8_t {
  ok = 0,
  unknown_id = 1,        // no message with this id (and id format) in the database
  too_short = 2,         // fewer payload bytes than the message defines: nothing decoded
  not_data_frame = 3,    // remote or error frame
  longer_than_defined = 4,  // more bytes than defined: decoded, extra bytes ignored (as cantools)
  unknown_multiplexer = 5,  // a multiplexer's value selects nothing (no child signal, no VAL_ entry):
                            // the signals it would select are absent (cantools refuses the frame)
  signal_beyond_frame = 6,  // lenient-mode signals that overrun the message and the frame: those are
                            // absent, the others decoded (cantools refuses the frame)
};

const char* to_string(DecodeStatus status) noexcept;

struct DecodeResult {
  DecodeStatus status = DecodeStatus::unknown_id;
  int message = -1;  // index into Database::messages, -1 if unknown
};

class Decoder {
 public:
  explicit Decoder(const Database& database);

  const Database& database() const noexcept { return database_; }
  // Index of the message with this id, or -1. Binary search, noexcept.
  int find(std::uint32_t id, bool extended) const noexcept;
  std::size_t signal_count(int message) const noexcept;
  // Largest signal count of any message (size for caller buffers).
  std::size_t max_signal_count() const noexcept { return max_signals_; }

  // Decodes `frame`. `values` and `present` must have room for signal_count(message)
  // entries (max_signal_count() is always enough); present[i] = 1 when signal i is in
  // this frame (multiplexing), else 0 and values[i] = 0.
  DecodeResult decode(const Frame& frame, double* values, std::uint8_t* present) const noexcept;

  // Raw (unscaled) integer of one signal, for counters and checksums. Returns false if the
  // frame is too short. Signed signals are sign-extended.
  bool raw_value(int message, std::size_t signal, const Frame& frame, std::int64_t& raw) const noexcept;

  // Encodes physical values (one per signal of the message; multiplexed signals not
  // selected by their multiplexer's value in `values` are skipped) into frame data, rounding to the nearest
  // raw step and saturating at the raw range. Sets id, length, extended; noexcept.
  bool encode(int message, const double* values, Frame& frame) const noexcept;

 private:
  struct SignalPlan;
  struct MessagePlan {
    std::uint32_t key = 0;  // id | extended << 31
    unsigned first_signal = 0;
    unsigned signal_count = 0;
    unsigned length = 0;
    int multiplexer = -1;   // local index of the first root multiplexer (encode)
    unsigned first_order = 0;  // evaluation order (multiplexers before what they select) in order_
    bool word_path = true;     // integer signals in bytes 0..7, no multiplexing: decoded from two words
  };

  Database database_;
  std::vector<MessagePlan> messages_;      // in database order
  std::vector<std::uint32_t> sorted_keys_;  // lookup: key → message index
  std::vector<int> sorted_index_;
  std::vector<int> standard_index_;         // 11-bit id → message index or -1 (no search)
  std::vector<SignalPlan> signals_;
  std::vector<unsigned> order_;              // per message: local signal indices, parents first
  std::vector<MultiplexerRange> ranges_;     // pool of multiplexer id ranges
  std::size_t max_signals_ = 0;

  bool present_in(const MessagePlan& mp, const std::uint8_t* present, const std::uint8_t* data, unsigned i,
                  unsigned length, bool& overrun) const noexcept;

 public:
  ~Decoder();
  Decoder(const Decoder&);
  Decoder(Decoder&&) noexcept;
  Decoder& operator=(const Decoder&) = delete;
};

}  // namespace tyrefric::can
