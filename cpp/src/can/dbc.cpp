// DBC parsing in three steps, mirroring cantools' loader so that both read the same files
// the same way: (1) text → tokens with cantools' token rules (numbers, words, strings with
// \" escapes, // comments), (2) tokens → statements, each parsed by its grammar, (3)
// statements → messages: attributes, value tables, float types and extended multiplexing
// applied after the whole file is read (DBC statements may come in any order).
// Strict mode throws at the first problem; lenient mode repairs it the way cantools'
// strict=False does (or, for syntax errors cantools always rejects, resynchronises at the
// next statement) and writes a note. Statements that do not change decoding are counted in
// one note per keyword, so the report says what was skipped without listing every comment.
#include "tyrefric/can/dbc.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "detail/bit_layout.hpp"
#include "tyrefric/can/frame.hpp"

namespace tyrefric::can {
namespace {

constexpr std::uint32_t kDbcExtendedBit = 0x80000000u;
constexpr const char* kIndependentSignals = "VECTOR__INDEPENDENT_SIG_MSG";

// ---------------------------------------------------------------------------------------
// Tokens (cantools' DbcParser.tokenize).

enum class Tok : std::uint8_t { number, word, keyword, string, punct };

struct Token {
  Tok kind = Tok::punct;
  std::string text;
  std::size_t line = 0;
  bool first_on_line = false;
};

const std::set<std::string, std::less<>>& keywords() {
  static const std::set<std::string, std::less<>> k = {
      "BA_",         "BA_DEF_",      "BA_DEF_DEF_",  "BA_DEF_DEF_REL_", "BA_DEF_REL_", "BA_DEF_SGTYPE_",
      "BA_REL_",     "BA_SGTYPE_",   "BO_",          "BO_TX_BU_",       "BS_",         "BU_",
      "BU_BO_REL_",  "BU_EV_REL_",   "BU_SG_REL_",   "CAT_",            "CAT_DEF_",    "CM_",
      "ENVVAR_DATA_", "EV_",         "EV_DATA_",     "FILTER",          "NS_",         "NS_DESC_",
      "SG_",         "SG_MUL_VAL_",  "SGTYPE_",      "SGTYPE_VAL_",     "SIG_GROUP_",  "SIG_TYPE_REF_",
      "SIG_VALTYPE_", "SIGTYPE_VALTYPE_", "VAL_",    "VAL_TABLE_",      "VERSION"};
  return k;
}

// Keywords that start a statement (the others only appear inside one: CM_ SG_ ..., BA_ BO_ ...).
bool starts_statement(const Token& t) {
  return t.kind == Tok::keyword && t.text != "SG_" && t.text != "BU_SG_REL_" && t.text != "BU_BO_REL_" &&
         t.text != "BU_EV_REL_" && t.text != "NS_DESC_";
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_word_char(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || is_digit(c) || c == '_'; }

struct Lexed {
  std::vector<Token> tokens;
  std::vector<DbcNote> notes;
};

Lexed tokenize(std::string_view s, const std::string& source, bool strict) {
  Lexed out;
  std::size_t i = 0, line = 1;
  bool line_start = true;
  auto push = [&](Tok kind, std::string text, std::size_t at_line) {
    out.tokens.push_back({kind, std::move(text), at_line, line_start});
    line_start = false;
  };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line, ++i, line_start = true;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (is_digit(c) || ((c == '-' || c == '+') && i + 1 < s.size() && is_digit(s[i + 1]))) {
      // [-+]?\d+\.?\d*([eE][+-]?\d+)?
      const std::size_t b = i;
      if (c == '-' || c == '+') ++i;
      while (i < s.size() && is_digit(s[i])) ++i;
      if (i < s.size() && s[i] == '.') {
        ++i;
        while (i < s.size() && is_digit(s[i])) ++i;
      }
      if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        std::size_t j = i + 1;
        if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
        if (j < s.size() && is_digit(s[j])) {
          while (j < s.size() && is_digit(s[j])) ++j;
          i = j;
        }
      }
      push(Tok::number, std::string(s.substr(b, i - b)), line);
    } else if (is_word_char(c)) {
      const std::size_t b = i;
      while (i < s.size() && is_word_char(s[i])) ++i;
      std::string w(s.substr(b, i - b));
      const Tok kind = keywords().count(w) ? Tok::keyword : Tok::word;
      push(kind, std::move(w), line);
    } else if (c == '"') {
      const std::size_t at = line;
      std::string text;
      ++i;
      bool closed = false;
      while (i < s.size()) {
        if (s[i] == '\\' && i + 1 < s.size() && s[i + 1] == '"') {
          text.push_back('"');
          i += 2;
        } else if (s[i] == '"') {
          ++i;
          closed = true;
          break;
        } else {
          if (s[i] == '\n') ++line;
          text.push_back(s[i++]);
        }
      }
      if (!closed) throw DbcError(source, at, "unterminated string");
      push(Tok::string, std::move(text), at);
    } else if (std::strchr("()[],|@;:+-", c)) {
      push(Tok::punct, std::string(1, c), line);
      ++i;
    } else {
      const std::string what = "unexpected character '" + std::string(1, c) + "'";
      if (strict) throw DbcError(source, line, what);
      out.notes.push_back({line, DbcNote::Kind::lenient, what + " ignored"});
      ++i;
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Statements.

struct Failure {
  std::size_t line;
  std::string message;
};

struct RawSignal {
  Signal signal;          // name = SG_ name until long names are applied
  std::string marker;     // multiplexer indicator as written ("", "M", "m3", "m2M", ...)
  std::size_t line = 0;
};

struct RawMessage {
  std::uint32_t raw_id = 0;  // with the DBC's bit 31
  std::string name;
  unsigned length = 0;
  std::string transmitter;
  std::vector<RawSignal> signals;
  std::size_t line = 0;
};

struct AttributeDefinition {
  std::string object;  // "", "BO_", "SG_", "BU_", "EV_"
  std::string type;    // INT, HEX, FLOAT, STRING, ENUM
  std::vector<std::string> choices;
  std::string default_value;
  bool has_default = false;
};

struct Attribute {
  std::string name, object, signal, value;
  std::uint32_t raw_id = 0;
  std::size_t line = 0;
};

struct ValueTable {
  std::uint32_t raw_id = 0;
  std::string signal;
  std::vector<ValueDescription> table;
  std::size_t line = 0;
};

struct ValueType_ {
  std::uint32_t raw_id = 0;
  std::string signal;
  std::uint64_t kind = 0;
  std::size_t line = 0;
};

struct MuxValues {
  std::uint32_t raw_id = 0;
  std::string signal, multiplexer;
  std::vector<MultiplexerRange> ranges;
  std::size_t line = 0;
};

class Parser {
 public:
  Parser(std::vector<Token> tokens, std::string source, bool strict)
      : t_(std::move(tokens)), source_(std::move(source)), strict_(strict) {}

  std::vector<RawMessage> messages;
  std::map<std::string, AttributeDefinition> definitions;
  std::vector<Attribute> attributes;
  std::vector<ValueTable> values;
  std::vector<ValueType_> value_types;
  std::vector<MuxValues> mux_values;
  std::vector<DbcNote> notes;
  std::map<std::string, std::pair<std::size_t, std::size_t>> skipped;  // keyword → (count, first line)

  void run() {
    while (p_ < t_.size()) {
      const std::size_t begin = p_;
      try {
        statement();
      } catch (const Failure& f) {
        if (strict_) throw DbcError(source_, f.line, f.message);
        const std::string what = t_[begin].text;
        notes.push_back({f.line, DbcNote::Kind::dropped, what + " statement at line " +
                                                             std::to_string(t_[begin].line) + " not read: " + f.message});
        p_ = std::max(p_, begin + 1);
        resync(false);
      }
    }
  }

 private:
  std::vector<Token> t_;
  std::string source_;
  bool strict_;
  std::size_t p_ = 0;

  bool at_end() const { return p_ >= t_.size(); }
  std::size_t line() const { return at_end() ? (t_.empty() ? 1 : t_.back().line) : t_[p_].line; }
  std::string describe() const { return at_end() ? "end of file" : "'" + t_[p_].text + "'"; }
  [[noreturn]] void fail(const std::string& message) const { throw Failure{line(), message}; }

  bool is_punct(char c) const { return !at_end() && t_[p_].kind == Tok::punct && t_[p_].text[0] == c; }
  bool is_keyword(const char* k) const { return !at_end() && t_[p_].kind == Tok::keyword && t_[p_].text == k; }
  bool accept(char c) {
    if (!is_punct(c)) return false;
    ++p_;
    return true;
  }
  void expect(char c, const char* what) {
    if (!accept(c)) fail(std::string("expected '") + c + "' " + what + ", got " + describe());
  }
  std::string word(const char* what) {
    if (at_end() || t_[p_].kind != Tok::word) fail(std::string("expected ") + what + ", got " + describe());
    return t_[p_++].text;
  }
  std::string string(const char* what) {
    if (at_end() || t_[p_].kind != Tok::string) fail(std::string("expected ") + what + " (a quoted string), got " + describe());
    return t_[p_++].text;
  }
  std::string number_text(const char* what) {
    if (at_end() || t_[p_].kind != Tok::number) fail(std::string("expected ") + what + " (a number), got " + describe());
    return t_[p_++].text;
  }
  double number(const char* what) {
    const std::string s = number_text(what);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (!std::isfinite(v)) {
      --p_;
      fail(std::string(what) + ": expected a finite number, got '" + s + "'");
    }
    return v;
  }
  std::int64_t integer(const char* what, std::int64_t lo, std::int64_t hi) {
    const std::string s = number_text(what);
    const bool integral = s.find_first_of(".eE") == std::string::npos;
    errno = 0;
    char* end = nullptr;
    const long long v = integral ? std::strtoll(s.c_str(), &end, 10) : 0;
    if (!integral || errno == ERANGE || v < lo || v > hi) {
      --p_;
      fail(std::string(what) + ": expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + s + "'");
    }
    return v;
  }
  std::uint32_t frame_id() { return static_cast<std::uint32_t>(integer("message id", 0, 0xFFFFFFFFll)); }

  // Past the ';' that ends the current statement. A statement keyword at the start of a
  // line before it means the ';' is missing (a CM_ "..." without ';' must not swallow the
  // BO_ that follows): strict mode fails, lenient mode ends the statement there.
  void end_statement(const std::string& keyword, std::size_t start_line) {
    while (!at_end()) {
      if (accept(';')) return;
      if (t_[p_].first_on_line && starts_statement(t_[p_])) {
        if (strict_) fail(keyword + " (line " + std::to_string(start_line) + "): expected ';' before " + describe());
        notes.push_back({start_line, DbcNote::Kind::lenient,
                         keyword + " has no ';': ended before " + describe() + " at line " + std::to_string(line())});
        return;
      }
      ++p_;
    }
    if (strict_) fail(keyword + " (line " + std::to_string(start_line) + "): expected ';', got end of file");
    notes.push_back({start_line, DbcNote::Kind::lenient, keyword + " has no ';' before the end of the file"});
  }
  void expect_end(const std::string& keyword, std::size_t start_line) {
    if (!is_punct(';')) fail("expected ';' to end " + keyword + ", got " + describe());
    end_statement(keyword, start_line);
  }
  // Lenient recovery: to the next statement keyword at a line start, or past the next ';'.
  void resync(bool stop_at_signal) {
    while (!at_end()) {
      if (accept(';')) return;
      const Token& k = t_[p_];
      if (k.first_on_line && (starts_statement(k) || (stop_at_signal && k.kind == Tok::keyword && k.text == "SG_"))) return;
      ++p_;
    }
  }
  void count_skipped(const std::string& keyword, std::size_t at) {
    auto& e = skipped[keyword];
    if (e.first == 0) e.second = at;
    ++e.first;
  }

  void statement() {
    const Token& k = t_[p_];
    if (k.kind != Tok::keyword) fail("expected a statement keyword, got " + describe());
    const std::string kw = k.text;
    const std::size_t at = k.line;
    ++p_;
    if (kw == "BO_") return message(at);
    if (kw == "SG_") fail("SG_ outside a message (no BO_ before it)");
    if (kw == "VERSION") return void(string("version"));
    if (kw == "NS_") {
      expect(':', "after NS_");
      // cantools: AnyUntil(Sequence(Any(), ':')) — the symbol list ends before "X :".
      while (p_ + 1 < t_.size() && !(t_[p_ + 1].kind == Tok::punct && t_[p_ + 1].text == ":")) ++p_;
      if (p_ + 1 >= t_.size()) p_ = t_.size();
      return;
    }
    if (kw == "BS_") {
      expect(':', "after BS_");
      if (!at_end() && t_[p_].kind == Tok::number) {  // BS_: baudrate : BTR1 , BTR2
        number("baud rate"), expect(':', "after the baud rate"), number("BTR1"), expect(',', "after BTR1"), number("BTR2");
      }
      return;
    }
    if (kw == "BU_") {
      expect(':', "after BU_");
      while (!at_end() && t_[p_].kind == Tok::word) ++p_;  // node names, on as many lines as written
      return;
    }
    if (kw == "VAL_") return value_table(at);
    if (kw == "SIG_VALTYPE_") return value_type(at);
    if (kw == "SG_MUL_VAL_") return multiplexer_values(at);
    if (kw == "BA_DEF_") return attribute_definition(at);
    if (kw == "BA_DEF_DEF_") return attribute_default(at);
    if (kw == "BA_") return attribute(at);
    count_skipped(kw, at);
    end_statement(kw, at);  // CM_, VAL_TABLE_, BO_TX_BU_, SIG_GROUP_, EV_, BA_REL_, ...
  }

  void message(std::size_t at) {
    RawMessage m;
    m.line = at;
    m.raw_id = frame_id();
    m.name = word("message name");
    expect(':', "after the message name");
    m.length = static_cast<unsigned>(integer("message length", 0, 64));
    if (!at_end() && t_[p_].kind == Tok::word) m.transmitter = t_[p_++].text;
    while (is_keyword("SG_")) {
      const std::size_t begin = p_;
      ++p_;
      try {
        m.signals.push_back(signal());
      } catch (const Failure& f) {
        if (strict_) throw;
        const std::string name = begin + 1 < t_.size() ? t_[begin + 1].text : "?";
        notes.push_back({f.line, DbcNote::Kind::dropped,
                         "signal '" + name + "' of message '" + m.name + "' not read: " + f.message});
        p_ = std::max(p_, begin + 1);
        resync(true);
      }
    }
    messages.push_back(std::move(m));
  }

  RawSignal signal() {
    RawSignal r;
    r.line = line();
    Signal& sig = r.signal;
    sig.name = word("signal name");
    if (!at_end() && t_[p_].kind == Tok::word) r.marker = t_[p_++].text;
    expect(':', "after the signal name");
    sig.start_bit = static_cast<unsigned>(integer("start bit", 0, 511));
    expect('|', "between start bit and size");
    sig.size = static_cast<unsigned>(integer("signal size", 0, 64));
    expect('@', "before the byte order");
    // "@1+" lexes as '@' 1 '+'; "@0-" as '@' 0 '-'.
    const auto order = integer("byte order", 0, 9);
    if (order > 1) {
      --p_;
      fail("signal '" + sig.name + "': byte order must be 0 (Motorola) or 1 (Intel), got " + std::to_string(order));
    }
    sig.byte_order = order == 1 ? ByteOrder::little_endian : ByteOrder::big_endian;
    if (accept('-')) {
      sig.type = ValueType::signed_integer;
    } else if (accept('+')) {
      sig.type = ValueType::unsigned_integer;
    } else {
      fail("signal '" + sig.name + "': expected '+' or '-' after the byte order, got " + describe());
    }
    expect('(', "before factor,offset");
    sig.factor = number("factor");
    expect(',', "between factor and offset");
    sig.offset = number("offset");
    expect(')', "after factor,offset");
    expect('[', "before min|max");
    sig.minimum = number("minimum");
    expect('|', "between minimum and maximum");
    sig.maximum = number("maximum");
    expect(']', "after min|max");
    sig.unit = string("unit");
    while (!at_end() && (t_[p_].kind == Tok::word || is_punct(','))) {
      if (t_[p_].kind == Tok::word) sig.receivers.push_back(t_[p_].text);
      ++p_;
    }
    if (sig.size == 0) throw Failure{r.line, "signal '" + sig.name + "': size must be 1..64 bits, got 0"};
    if (sig.factor == 0.0) throw Failure{r.line, "signal '" + sig.name + "': factor must not be 0"};
    return r;
  }

  void value_table(std::size_t at) {
    // VAL_ [<id>] <signal or env var> {<value> "<text>"} ;
    ValueTable v;
    v.line = at;
    const bool has_id = !at_end() && t_[p_].kind == Tok::number;
    if (has_id) v.raw_id = frame_id();
    v.signal = word("signal name");
    while (!at_end() && t_[p_].kind == Tok::number) {
      ValueDescription d;
      d.value = integer("value", INT64_MIN, INT64_MAX);
      d.text = string("value description");
      v.table.push_back(std::move(d));
    }
    expect_end("VAL_", at);
    if (!has_id) return count_skipped("VAL_ (environment variable)", at);
    if (!v.table.empty()) values.push_back(std::move(v));
  }

  void value_type(std::size_t at) {
    ValueType_ v;
    v.line = at;
    v.raw_id = frame_id();
    v.signal = word("signal name");
    accept(':');
    v.kind = static_cast<std::uint64_t>(integer("signal value type", 0, 3));
    expect_end("SIG_VALTYPE_", at);
    value_types.push_back(std::move(v));
  }

  void multiplexer_values(std::size_t at) {
    // SG_MUL_VAL_ <id> <signal> <multiplexer> <lo>-<hi> {, <lo>-<hi>} ;  ("3-5" lexes as 3 and -5)
    MuxValues v;
    v.line = at;
    v.raw_id = frame_id();
    v.signal = word("signal name");
    v.multiplexer = word("multiplexer signal name");
    do {
      MultiplexerRange r;
      r.first = integer("multiplexer range start", 0, INT64_MAX);
      const std::string hi = number_text("multiplexer range end");
      if (hi.size() < 2 || hi[0] != '-' || hi.find_first_not_of("0123456789", 1) != std::string::npos) {
        --p_;
        fail("SG_MUL_VAL_: expected a range 'low-high', got '" + std::to_string(r.first) + hi + "'");
      }
      r.last = std::strtoll(hi.c_str() + 1, nullptr, 10);
      if (r.last < r.first) {
        --p_;
        fail("SG_MUL_VAL_: range " + std::to_string(r.first) + hi + " is empty");
      }
      v.ranges.push_back(r);
    } while (accept(','));
    expect_end("SG_MUL_VAL_", at);
    mux_values.push_back(std::move(v));
  }

  void attribute_definition(std::size_t at) {
    // BA_DEF_ [BU_|BO_|SG_|EV_] "<name>" <type> [<min> <max> | "<choice>",...] ;
    AttributeDefinition d;
    if (!at_end() && t_[p_].kind == Tok::keyword) d.object = t_[p_++].text;
    const std::string name = string("attribute name");
    d.type = word("attribute type");
    if (d.type == "ENUM") {
      while (!at_end() && t_[p_].kind == Tok::string) {
        d.choices.push_back(t_[p_++].text);
        if (!accept(',')) break;
      }
    }
    end_statement("BA_DEF_", at);
    definitions[name] = d;  // a default may have come first
  }

  void attribute_default(std::size_t at) {
    const std::string name = string("attribute name");
    if (at_end() || (t_[p_].kind != Tok::number && t_[p_].kind != Tok::string)) fail("expected an attribute default, got " + describe());
    const std::string value = t_[p_++].text;
    expect_end("BA_DEF_DEF_", at);
    auto& d = definitions[name];
    d.default_value = value, d.has_default = true;
  }

  void attribute(std::size_t at) {
    // BA_ "<name>" [BU_ <node> | BO_ <id> | SG_ <id> <signal> | EV_ <var>] <value> ;
    Attribute a;
    a.line = at;
    a.name = string("attribute name");
    if (is_keyword("BO_") || is_keyword("SG_") || is_keyword("BU_") || is_keyword("EV_")) {
      a.object = t_[p_++].text;
      if (a.object == "BO_" || a.object == "SG_") {
        a.raw_id = frame_id();
        if (a.object == "SG_") a.signal = word("signal name");
      } else {
        word("object name");
      }
    }
    if (at_end() || (t_[p_].kind != Tok::number && t_[p_].kind != Tok::string)) fail("expected an attribute value, got " + describe());
    a.value = t_[p_++].text;
    expect_end("BA_", at);
    attributes.push_back(std::move(a));
  }
};

// ---------------------------------------------------------------------------------------
// Statements → database.

bool ids_contain(const std::vector<MultiplexerRange>& ids, std::int64_t v) {
  for (const auto& r : ids) {
    if (v >= r.first && v <= r.last) return true;
  }
  return false;
}

std::vector<MultiplexerRange> normalised(std::vector<MultiplexerRange> ids) {
  std::sort(ids.begin(), ids.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<MultiplexerRange> out;
  for (const auto& r : ids) {
    if (!out.empty() && r.first <= out.back().last + 1) {
      out.back().last = std::max(out.back().last, r.last);
    } else {
      out.push_back(r);
    }
  }
  return out;
}

// The ids a multiplexer selects anything for: its children's ids and its VAL_ keys (cantools).
std::vector<MultiplexerRange> selectable_ids(const Message& m, std::size_t mux) {
  std::vector<MultiplexerRange> ids;
  for (const auto& s : m.signals) {
    if (s.multiplexer == static_cast<int>(mux)) ids.insert(ids.end(), s.multiplexer_ids.begin(), s.multiplexer_ids.end());
  }
  for (const auto& d : m.signals[mux].value_descriptions) ids.push_back({d.value, d.value});
  return normalised(std::move(ids));
}

// cantools' strict check (_check_signal_tree): bits of signals that can be present together
// must not overlap; children of different multiplexer values may share bits.
class OverlapCheck {
 public:
  OverlapCheck(const Message& m) : m_(m) {}
  // First "A and B overlap" found, or "".
  std::string run() {
    std::vector<int> bits(64 * 8, -1);
    return node(bits, -1, 0, true);
  }

 private:
  const Message& m_;

  std::string place(std::vector<int>& bits, std::size_t k) {
    const Signal& s = m_.signals[k];
    detail::BitLayout layout;
    if (!detail::make_layout(s.start_bit, s.size, s.byte_order, 64, layout)) return "";
    for (unsigned g = 0; g < layout.count; ++g) {
      const auto& seg = layout.segments[g];
      for (unsigned b = 0; b < 8; ++b) {
        if (!((seg.mask << seg.shift) & (1u << b))) continue;
        int& owner = bits[seg.byte * 8u + b];
        if (owner >= 0) return "signals '" + s.name + "' and '" + m_.signals[static_cast<std::size_t>(owner)].name + "' overlap";
        owner = static_cast<int>(k);
      }
    }
    return "";
  }
  std::string node(std::vector<int>& bits, int parent, std::int64_t id, bool root) {
    for (std::size_t k = 0; k < m_.signals.size(); ++k) {
      const Signal& s = m_.signals[k];
      if (s.multiplexer != parent || (!root && !ids_contain(s.multiplexer_ids, id))) continue;
      std::string e = place(bits, k);
      if (!e.empty()) return e;
      if (!s.is_multiplexer) continue;
      const std::vector<int> before = bits;
      for (const auto& r : selectable_ids(m_, k)) {
        for (std::int64_t v = r.first; v <= r.last && v - r.first < 4096; ++v) {
          std::vector<int> child = before;
          e = node(child, static_cast<int>(k), v, false);
          if (!e.empty()) return e;
          for (std::size_t b = 0; b < bits.size(); ++b) {
            if (child[b] >= 0) bits[b] = child[b];
          }
        }
      }
    }
    return "";
  }
};

bool valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;  // continuation bytes
    if (c < 0x80) {
      n = 0;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 2;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 3;
    } else {
      return false;
    }
    if (n > 0 && i + n >= s.size()) return false;  // truncated sequence
    for (std::size_t k = 1; k <= n; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
    }
    i += n + 1;
  }
  return true;
}

}  // namespace

std::string dbc_text_to_utf8(std::string_view text) {
  if (valid_utf8(text)) return std::string(text);
  // Windows-1252 0x80..0x9F; the five undefined codes become U+FFFD (Python's errors="replace").
  static const char16_t high[32] = {0x20AC, 0xFFFD, 0x201A, 0x0192, 0x201E, 0x2026, 0x2020, 0x2021, 0x02C6, 0x2030, 0x0160,
                                    0x2039, 0x0152, 0xFFFD, 0x017D, 0xFFFD, 0xFFFD, 0x2018, 0x2019, 0x201C, 0x201D, 0x2022,
                                    0x2013, 0x2014, 0x02DC, 0x2122, 0x0161, 0x203A, 0x0153, 0xFFFD, 0x017E, 0x0178};
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    const unsigned cp = c < 0x80 ? c : c < 0xA0 ? high[c - 0x80] : c;
    if (cp < 0x80) {
      out.push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
      out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else {
      out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
      out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
  }
  return out;
}

const char* to_string(DbcNote::Kind kind) noexcept {
  switch (kind) {
    case DbcNote::Kind::skipped: return "skipped";
    case DbcNote::Kind::dropped: return "dropped";
    case DbcNote::Kind::lenient: return "lenient";
    case DbcNote::Kind::changed: return "changed";
  }
  return "unknown";
}

bool Signal::selected_by(std::int64_t raw) const noexcept { return ids_contain(multiplexer_ids, raw); }

const Signal* Message::find_signal(std::string_view signal_name) const noexcept {
  for (const auto& sig : signals) {
    if (sig.name == signal_name) return &sig;
  }
  return nullptr;
}

DbcError::DbcError(const std::string& source, std::size_t line, const std::string& message)
    : std::invalid_argument(source + ":" + std::to_string(line) + ": " + message), line_(line) {}

const Message* Database::find(std::uint32_t id, bool extended) const noexcept {
  for (const auto& m : messages) {
    if (m.id == id && m.extended == extended) return &m;
  }
  return nullptr;
}

const Message* Database::find(std::string_view message_name) const noexcept {
  for (const auto& m : messages) {
    if (m.name == message_name) return &m;
  }
  return nullptr;
}

Database parse_dbc(std::string_view raw_text, std::string_view source_name, DbcOptions options) {
  Database db;
  db.source = std::string(source_name);
  const bool strict = options.strict;
  const std::string text = dbc_text_to_utf8(raw_text);
  Lexed lexed = tokenize(text, db.source, strict);
  Parser parser(std::move(lexed.tokens), db.source, strict);
  parser.notes = std::move(lexed.notes);
  parser.run();
  std::vector<DbcNote>& notes = parser.notes;
  // A problem: an error in strict mode, a note in lenient mode.
  // `repair` says what lenient mode did about it.
  auto problem = [&](std::size_t line, DbcNote::Kind kind, const std::string& message, const std::string& repair = "") {
    if (strict) throw DbcError(db.source, line, message);
    notes.push_back({line, kind, repair.empty() ? message : message + "; " + repair});
  };

  // Messages: the pseudo-message of unassigned signals first (its id is out of range on purpose).
  std::map<std::uint32_t, std::size_t> by_raw_id;  // DBC id (with bit 31) → index in db.messages
  std::vector<std::vector<std::string>> markers;   // per kept message, per signal
  std::vector<std::vector<std::string>> short_names;
  for (auto& rm : parser.messages) {
    if (rm.name == kIndependentSignals) {
      notes.push_back({rm.line, DbcNote::Kind::skipped,
                       std::string(kIndependentSignals) + ": " + std::to_string(rm.signals.size()) +
                           " signals assigned to no message are not kept (as cantools)"});
      continue;
    }
    Message m;
    m.line = rm.line;
    m.extended = (rm.raw_id & kDbcExtendedBit) != 0;
    m.id = rm.raw_id & ~kDbcExtendedBit;
    m.name = rm.name;
    m.length = rm.length;
    m.transmitter = rm.transmitter;
    if (m.extended ? m.id > kExtendedIdMask : m.id > kStandardIdMask) {
      problem(rm.line, DbcNote::Kind::dropped, "message '" + m.name + "': id " + std::to_string(rm.raw_id) +
                                                   " is out of range for a " + (m.extended ? "29" : "11") + "-bit id",
              "message not kept");
      continue;
    }
    std::vector<std::string> mk, sn;
    for (auto& rs : rm.signals) {
      bool duplicate = false;
      for (const auto& other : m.signals) duplicate = duplicate || other.name == rs.signal.name;
      if (duplicate) {
        problem(rs.line, DbcNote::Kind::dropped, "message '" + m.name + "': duplicate signal '" + rs.signal.name + "'",
                "the second is not kept");
        continue;
      }
      Signal& sig = rs.signal;
      if (!detail::signal_fits(sig.start_bit, sig.size, sig.byte_order, m.length)) {
        const std::string where = "signal '" + sig.name + "' (start " + std::to_string(sig.start_bit) + ", size " +
                                  std::to_string(sig.size) + ") does not fit message '" + m.name + "' of " +
                                  std::to_string(m.length) + " bytes";
        if (!detail::signal_fits(sig.start_bit, sig.size, sig.byte_order, kFdMaxLength)) {
          problem(rs.line, DbcNote::Kind::dropped, where, "nor 64 bytes: signal not kept");
          continue;
        }
        problem(rs.line, DbcNote::Kind::lenient, where, "kept, decoded only from frames long enough to hold it");
        sig.overruns_message = true;
      }
      mk.push_back(rs.marker);
      sn.push_back(sig.name);
      m.signals.push_back(std::move(sig));
    }
    const auto found = by_raw_id.find(rm.raw_id);
    if (found != by_raw_id.end()) {
      problem(rm.line, DbcNote::Kind::dropped, "duplicate message id " + std::to_string(m.id),
              "'" + m.name + "' replaces '" + db.messages[found->second].name + "' (as cantools' id lookup), which is not kept");
      db.messages[found->second] = std::move(m);
      markers[found->second] = std::move(mk);
      short_names[found->second] = std::move(sn);
      continue;
    }
    by_raw_id[rm.raw_id] = db.messages.size();
    db.messages.push_back(std::move(m));
    markers.push_back(std::move(mk));
    short_names.push_back(std::move(sn));
  }
  auto message_of = [&](std::uint32_t raw_id) -> int {
    const auto it = by_raw_id.find(raw_id);
    return it == by_raw_id.end() ? -1 : static_cast<int>(it->second);
  };
  auto signal_of = [&](int mi, const std::string& short_name) -> int {
    if (mi < 0) return -1;
    const auto& names = short_names[static_cast<std::size_t>(mi)];
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == short_name) return static_cast<int>(k);
    }
    return -1;
  };
  auto independent = [&](std::uint32_t raw_id) {
    for (const auto& rm : parser.messages) {
      if (rm.raw_id == raw_id && rm.name == kIndependentSignals) return true;
    }
    return false;
  };

  // Value tables and float types.
  for (auto& v : parser.values) {
    const int mi = message_of(v.raw_id);
    const int si = signal_of(mi, v.signal);
    if (si < 0) {
      if (independent(v.raw_id)) continue;
      problem(v.line, DbcNote::Kind::skipped, "VAL_ " + std::to_string(v.raw_id) + " " + v.signal + ": no such signal");
      continue;
    }
    // Later entries win, as in cantools' OrderedDict.
    std::vector<ValueDescription> table;
    for (auto& d : v.table) {
      auto same = std::find_if(table.begin(), table.end(), [&](const auto& e) { return e.value == d.value; });
      if (same != table.end()) {
        same->text = std::move(d.text);
      } else {
        table.push_back(std::move(d));
      }
    }
    db.messages[static_cast<std::size_t>(mi)].signals[static_cast<std::size_t>(si)].value_descriptions = std::move(table);
  }
  for (const auto& v : parser.value_types) {
    const int mi = message_of(v.raw_id);
    const int si = signal_of(mi, v.signal);
    if (si < 0) {
      if (independent(v.raw_id)) continue;
      problem(v.line, DbcNote::Kind::skipped, "SIG_VALTYPE_ " + std::to_string(v.raw_id) + " " + v.signal + ": no such signal");
      continue;
    }
    Signal& sig = db.messages[static_cast<std::size_t>(mi)].signals[static_cast<std::size_t>(si)];
    if (v.kind == 1 || v.kind == 2) {
      const unsigned want = v.kind == 1 ? 32 : 64;
      if (sig.size != want) {
        problem(v.line, DbcNote::Kind::changed, "signal '" + sig.name + "': SIG_VALTYPE_ " + std::to_string(v.kind) + " needs " +
                                                    std::to_string(want) + " bits, got " + std::to_string(sig.size),
                "kept as an integer");
        continue;
      }
      sig.type = v.kind == 1 ? ValueType::float32 : ValueType::float64;
    }
  }

  // Multiplexing, resolved as cantools does (_load_messages / _load_signals).
  std::map<std::uint32_t, std::map<std::string, std::map<std::string, std::vector<MultiplexerRange>>>> mul;  // id → mux → signal
  for (const auto& v : parser.mux_values) {
    const int mi = message_of(v.raw_id);
    if (signal_of(mi, v.signal) < 0 || signal_of(mi, v.multiplexer) < 0) {
      notes.push_back({v.line, DbcNote::Kind::skipped, "SG_MUL_VAL_ " + std::to_string(v.raw_id) + " " + v.signal + " " +
                                                           v.multiplexer + ": no such signal (ignored, as cantools)"});
      continue;
    }
    auto& ranges = mul[v.raw_id][v.multiplexer][v.signal];
    ranges = v.ranges;  // a repeated entry replaces the earlier one (cantools)
  }
  for (std::size_t mi = 0; mi < db.messages.size(); ++mi) {
    Message& m = db.messages[mi];
    const auto& mk = markers[mi];
    const auto& sn = short_names[mi];
    std::uint32_t raw_id = m.id | (m.extended ? kDbcExtendedBit : 0u);
    const auto mit = mul.find(raw_id);
    const auto* frame_mux = mit == mul.end() ? nullptr : &mit->second;
    std::map<std::string, std::string> multiplexer_of;  // signal → its SG_MUL_VAL_ multiplexer
    if (frame_mux) {
      for (const auto& [mux, items] : *frame_mux) {
        for (const auto& item : items) multiplexer_of[item.first] = mux;
      }
    }
    int top = -1, big_m = 0;
    for (std::size_t k = 0; k < mk.size(); ++k) {
      if (!mk[k].empty() && mk[k].back() == 'M') {
        ++big_m;
        if (top < 0) top = static_cast<int>(k);
      }
    }
    if (big_m != 1) top = -1;
    bool plain_note = false;
    for (std::size_t k = 0; k < m.signals.size(); ++k) {
      Signal& s = m.signals[k];
      const std::string& marker = mk[k];
      s.is_multiplexer = !marker.empty() && marker.back() == 'M';
      std::string mux_name;
      std::vector<MultiplexerRange> ids;
      bool number_ok = false;
      std::int64_t number = 0;
      if (!marker.empty() && marker[0] == 'm') {
        const std::string digits = marker.substr(1, marker.size() - 1 - (marker.back() == 'M' ? 1 : 0));
        number_ok = !digits.empty() && digits.size() <= 18 && digits.find_first_not_of("0123456789") == std::string::npos;
        if (number_ok) number = std::stoll(digits);
      }
      const bool marker_ok = marker.empty() || marker == "M" || number_ok;
      if (!marker_ok) {
        // cantools reads it as not multiplexed when the message has no single M, and fails otherwise.
        const std::string what = "message '" + m.name + "', signal '" + s.name + "': bad multiplexer indicator '" + marker + "'";
        if (top >= 0) {
          problem(m.line, DbcNote::Kind::changed, what, "signal kept as not multiplexed");
        } else {
          notes.push_back({m.line, DbcNote::Kind::changed, what + "; not multiplexed (no single M, as cantools)"});
        }
        continue;
      }
      if (marker.empty()) continue;  // cantools: a signal without indicator is never multiplexed
      if (top >= 0) {
        if (static_cast<int>(k) == top) continue;
        mux_name = sn[static_cast<std::size_t>(top)];
        if (!s.is_multiplexer) ids.push_back({number, number});
      } else {
        const auto of = multiplexer_of.find(sn[k]);
        if (of == multiplexer_of.end()) {
          if (!s.is_multiplexer && !plain_note) {
            notes.push_back({m.line, DbcNote::Kind::changed,
                             "message '" + m.name + "': " + (big_m == 0 ? "mN signals without a multiplexer M"
                                                                        : "several multiplexers and no SG_MUL_VAL_ for '" + s.name + "'") +
                                 ": decoded as not multiplexed (as cantools)"});
            plain_note = true;
          }
          continue;
        }
        mux_name = of->second;
      }
      if (frame_mux) {
        const auto e = frame_mux->find(mux_name);
        if (e != frame_mux->end()) {
          const auto r = e->second.find(sn[k]);
          if (r != e->second.end()) ids.insert(ids.end(), r->second.begin(), r->second.end());
        }
      }
      s.multiplexer = signal_of(static_cast<int>(mi), mux_name);
      s.multiplexer_ids = normalised(std::move(ids));
    }
    for (std::size_t k = 0; k < m.signals.size(); ++k) {
      if (m.signals[k].multiplexer < 0 && m.signals[k].is_multiplexer) {
        m.multiplexer = static_cast<int>(k);
        break;
      }
    }
  }

  // Attributes: VFrameFormat and long names change the database; the others are counted.
  static const char* const kFrameFormats[] = {"StandardCAN", "ExtendedCAN", "reserved", "J1939PG", "reserved", "reserved",
                                               "reserved",    "reserved",    "reserved", "reserved", "reserved", "reserved",
                                               "reserved",    "reserved",    "StandardCAN_FD", "ExtendedCAN_FD"};
  std::vector<std::string> frame_formats(std::begin(kFrameFormats), std::end(kFrameFormats));
  std::string default_format;
  const auto vff = parser.definitions.find("VFrameFormat");
  const bool has_vff = vff != parser.definitions.end() && !vff->second.type.empty();
  if (has_vff) {
    const auto& d = vff->second;
    if (d.type == "ENUM") frame_formats = d.choices;
    if (d.has_default) {
      if (d.type == "ENUM") {
        default_format = d.default_value;
      } else {
        const long long k = std::strtoll(d.default_value.c_str(), nullptr, 10);
        if (k >= 0 && k < static_cast<long long>(frame_formats.size())) default_format = frame_formats[static_cast<std::size_t>(k)];
      }
    }
    for (auto& m : db.messages) m.fd = default_format.size() >= 6 && default_format.compare(default_format.size() - 6, 6, "CAN_FD") == 0;
  }
  std::size_t other_attributes = 0, first_other = 0;
  std::vector<std::pair<std::size_t, std::string>> message_renames;  // (message, long name)
  std::vector<std::tuple<std::size_t, std::size_t, std::string>> signal_renames;
  for (const auto& a : parser.attributes) {
    const bool known = parser.definitions.count(a.name) && !parser.definitions.at(a.name).type.empty();
    if (a.name == "VFrameFormat" && a.object == "BO_") {
      const int mi = message_of(a.raw_id);
      if (!known || mi < 0) {
        notes.push_back({a.line, DbcNote::Kind::skipped, "BA_ \"VFrameFormat\" BO_ " + std::to_string(a.raw_id) +
                                                             (known ? ": no such message" : ": no BA_DEF_ for VFrameFormat")});
        continue;
      }
      const long long k = std::strtoll(a.value.c_str(), nullptr, 10);
      if (k < 0 || k >= static_cast<long long>(frame_formats.size())) {
        problem(a.line, DbcNote::Kind::skipped, "BA_ \"VFrameFormat\": value " + a.value + " is not one of the " +
                                                    std::to_string(frame_formats.size()) + " frame formats");
        continue;
      }
      const std::string& f = frame_formats[static_cast<std::size_t>(k)];
      db.messages[static_cast<std::size_t>(mi)].fd = f.size() >= 6 && f.compare(f.size() - 6, 6, "CAN_FD") == 0;
    } else if (a.name == "SystemMessageLongSymbol" && a.object == "BO_") {
      const int mi = message_of(a.raw_id);
      if (mi < 0) {
        notes.push_back({a.line, DbcNote::Kind::skipped, "BA_ \"SystemMessageLongSymbol\": no message " + std::to_string(a.raw_id)});
        continue;
      }
      message_renames.emplace_back(static_cast<std::size_t>(mi), a.value);
    } else if (a.name == "SystemSignalLongSymbol" && a.object == "SG_") {
      const int mi = message_of(a.raw_id);
      const int si = signal_of(mi, a.signal);
      if (si < 0) {
        if (!independent(a.raw_id)) {
          notes.push_back({a.line, DbcNote::Kind::skipped, "BA_ \"SystemSignalLongSymbol\": no signal " +
                                                               std::to_string(a.raw_id) + " " + a.signal});
        }
        continue;
      }
      signal_renames.emplace_back(static_cast<std::size_t>(mi), static_cast<std::size_t>(si), a.value);
    } else {
      if (other_attributes++ == 0) first_other = a.line;
    }
  }
  for (const auto& [mi, name] : message_renames) db.messages[mi].name = name;
  for (const auto& [mi, si, name] : signal_renames) db.messages[mi].signals[si].name = name;
  if (other_attributes) parser.skipped["BA_ (attributes that do not change decoding)"] = {other_attributes, first_other};

  // Names must be unique for lookups by name.
  {
    std::set<std::string> names;
    for (const auto& m : db.messages) {
      if (!names.insert(m.name).second) {
        problem(m.line, DbcNote::Kind::lenient, "duplicate message name '" + m.name + "'; lookups by name find the first");
      }
    }
  }
  // cantools strict: signals that can be present together must not overlap.
  for (const auto& m : db.messages) {
    const std::string overlap = OverlapCheck(m).run();
    if (!overlap.empty()) problem(m.line, DbcNote::Kind::lenient, "message '" + m.name + "': " + overlap, "kept");
  }
  for (const auto& [keyword, e] : parser.skipped) {
    notes.push_back({e.second, DbcNote::Kind::skipped, std::to_string(e.first) + " " + keyword + " statement" +
                                                           (e.first == 1 ? "" : "s") + " read and not kept (no effect on decoding)"});
  }
  std::stable_sort(notes.begin(), notes.end(), [](const DbcNote& a, const DbcNote& b) { return a.line < b.line; });
  db.report = std::move(notes);
  return db;
}

Database load_dbc(const std::string& path, DbcOptions options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::invalid_argument("DBC '" + path + "': is a directory, expected a DBC file");
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::invalid_argument("DBC '" + path + "': cannot open: " + std::strerror(errno));
  std::stringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw std::invalid_argument("DBC '" + path + "': cannot read");
  return parse_dbc(ss.str(), path, options);
}

}  // namespace tyrefric::can
