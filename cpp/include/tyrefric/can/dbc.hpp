#pragma once
// A CAN database read from a DBC file, with the statement grammar cantools reads
// (cantools is the oracle, see docs/can.md "DBC loading"). Kept: messages (BO_) and their
// signals (SG_: Intel/Motorola, signed/unsigned, factor/offset, min/max, unit, receivers),
// multiplexing (M, mN, cascaded mNM, extended SG_MUL_VAL_ ranges), value tables (VAL_),
// float types (SIG_VALTYPE_), and the BA_ attributes that change decoding or naming
// (VFrameFormat → CAN FD, SystemMessageLongSymbol / SystemSignalLongSymbol → names).
// Everything read but not kept, and everything the lenient mode accepted, is listed in
// Database::report with its line, so no message or signal is ever dropped silently.
// Text is UTF-8 if it is valid UTF-8, else Windows-1252 (as cantools reads DBCs).
// It is a description, not a decoder (see can/decoder.hpp).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tyrefric::can {

enum class ByteOrder : std::uint8_t {
  little_endian = 0,  // "@1", Intel: start bit is the LSB
  big_endian = 1,     // "@0", Motorola: start bit is the MSB (DBC sawtooth numbering)
};

enum class ValueType : std::uint8_t {
  unsigned_integer = 0,  // "+"
  signed_integer = 1,    // "-", two's complement
  float32 = 2,           // SIG_VALTYPE_ 1
  float64 = 3,           // SIG_VALTYPE_ 2
};

struct ValueDescription {
  std::int64_t value = 0;
  std::string text;
};

// Inclusive range of multiplexer raw values.
struct MultiplexerRange {
  std::int64_t first = 0;
  std::int64_t last = 0;
};

struct Signal {
  std::string name;        // SystemSignalLongSymbol if given, else the SG_ name
  unsigned start_bit = 0;  // as written in the DBC
  unsigned size = 0;       // bits, 1..64
  ByteOrder byte_order = ByteOrder::little_endian;
  ValueType type = ValueType::unsigned_integer;
  double factor = 1.0;
  double offset = 0.0;
  double minimum = 0.0;  // [physical unit]; min == max == 0 means "not given"
  double maximum = 0.0;
  std::string unit;
  std::vector<std::string> receivers;
  bool is_multiplexer = false;  // "M" or "mNM": selects other signals
  // The signal is present when signal `multiplexer` (an index into Message::signals) is
  // present, is a multiplexer, and its raw value lies in one of `multiplexer_ids`.
  // -1 = not multiplexed (always present). A multiplexed signal with no ids is never present
  // (as cantools).
  int multiplexer = -1;
  std::vector<MultiplexerRange> multiplexer_ids;  // sorted, disjoint
  std::vector<ValueDescription> value_descriptions;  // VAL_
  bool overruns_message = false;  // lenient mode only: the signal ends beyond Message::length

  bool selected_by(std::int64_t raw) const noexcept;
};

struct Message {
  std::uint32_t id = 0;     // 11- or 29-bit id (the DBC's bit 31 moved to `extended`)
  bool extended = false;
  bool fd = false;          // VFrameFormat StandardCAN_FD / ExtendedCAN_FD
  std::string name;         // SystemMessageLongSymbol if given, else the BO_ name
  unsigned length = 0;      // bytes (0..64)
  std::string transmitter;
  std::vector<Signal> signals;
  int multiplexer = -1;     // index of the first unmultiplexed multiplexer signal, or -1
  std::size_t line = 0;     // line of the BO_ statement

  const Signal* find_signal(std::string_view signal_name) const noexcept;
};

// A DBC that cannot be read: what() is "<source>:<line>: <message>".
class DbcError : public std::invalid_argument {
 public:
  DbcError(const std::string& source, std::size_t line, const std::string& message);
  std::size_t line() const noexcept { return line_; }

 private:
  std::size_t line_;
};

// One thing the loader read but did not keep as written, or kept only because it is lenient.
struct DbcNote {
  enum class Kind : std::uint8_t {
    skipped = 0,   // a statement or attribute with no effect on decoding (unknown keyword, ...)
    dropped = 1,   // a message or signal that is not in the database (always named)
    lenient = 2,   // kept although strict mode rejects it (overrun, overlap, syntax repaired)
    changed = 3,   // kept with a different meaning than written (mN without M → plain, ...)
  };
  std::size_t line = 0;
  Kind kind = Kind::skipped;
  std::string text;
};
const char* to_string(DbcNote::Kind kind) noexcept;

struct DbcOptions {
  // strict (cantools strict=True): syntax errors, signals that overrun their message or
  // overlap another, duplicate ids/names and unused VAL_/SIG_VALTYPE_ are errors.
  // lenient (strict=False): each is repaired or kept as cantools does, and listed in the report.
  bool strict = true;
};

struct Database {
  std::string source;  // file name or the name given to parse_dbc
  std::vector<Message> messages;
  std::vector<DbcNote> report;  // in line order

  const Message* find(std::uint32_t id, bool extended) const noexcept;
  const Message* find(std::string_view message_name) const noexcept;
};

// Parse DBC text (UTF-8 or Windows-1252); throws DbcError naming the line.
Database parse_dbc(std::string_view text, std::string_view source_name = "<dbc>", DbcOptions options = {});
// Load a DBC file; a directory or unreadable path is a std::invalid_argument naming it.
Database load_dbc(const std::string& path, DbcOptions options = {});

// Windows-1252 bytes → UTF-8 unless `text` already is valid UTF-8.
std::string dbc_text_to_utf8(std::string_view text);

}  // namespace tyrefric::can
