// candump log reading and writing (grammar: see candump_log.hpp / can-utils lib.h).
#include "tyrefric/can/candump_log.hpp"

#include <zlib.h>

#include <cerrno>
#include <charconv>
#include <cstring>

namespace tyrefric::can {
namespace {

constexpr char kHexUpper[] = "0123456789ABCDEF";

// Hex digit values by character; kNotHex marks the rest, so OR-ing a run of lookups tells
// whether every character was a digit (one branch per byte pair instead of three compares).
constexpr std::uint8_t kNotHex = 0x10;
struct HexTable {
  std::uint8_t value[256] = {};
  constexpr HexTable() {
    for (int c = 0; c < 256; ++c) {
      value[c] = c >= '0' && c <= '9'   ? static_cast<std::uint8_t>(c - '0')
                 : c >= 'A' && c <= 'F' ? static_cast<std::uint8_t>(c - 'A' + 10)
                 : c >= 'a' && c <= 'f' ? static_cast<std::uint8_t>(c - 'a' + 10)
                                        : kNotHex;
    }
  }
};
constexpr HexTable kHex;

std::uint8_t hex_value(char c) noexcept { return kHex.value[static_cast<unsigned char>(c)]; }

int nibble(char c) noexcept {
  const std::uint8_t v = hex_value(c);
  return v == kNotHex ? -1 : v;
}

std::uint64_t load_le64(const char* p) noexcept {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  v = __builtin_bswap64(v);
#endif
  return v;
}

// Eight ASCII digits as a little-endian word (first digit in the low byte): all digits?
bool all_digits(std::uint64_t v) noexcept {
  // High nibble 3 (0x30..0x3F), and still so after adding 6 (low nibble <= 9).
  return (v & 0xF0F0F0F0F0F0F0F0ull) == 0x3030303030303030ull &&
         ((v + 0x0606060606060606ull) & 0xF0F0F0F0F0F0F0F0ull) == 0x3030303030303030ull;
}

// Their value (most significant digit first), in three multiplications (fast_float's
// parse_eight_digits_unrolled).
std::uint32_t eight_digits(std::uint64_t v) noexcept {
  v -= 0x3030303030303030ull;
  v = v * 10 + (v >> 8);
  v = (((v & 0x000000FF000000FFull) * 0x000F424000000064ull) +
       (((v >> 16) & 0x000000FF000000FFull) * 0x0000271000000001ull)) >> 32;
  return static_cast<std::uint32_t>(v);
}

bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }

// Per byte of x (each < 0x80): 0x80 where lo < byte < hi (Bit Twiddling Hacks' hasbetween).
constexpr std::uint64_t kOnes = 0x0101010101010101ull;
std::uint64_t bytes_between(std::uint64_t x, unsigned lo, unsigned hi) noexcept {
  const std::uint64_t low7 = x & (kOnes * 127);
  return (kOnes * (127 + hi) - low7) & ~x & (low7 + kOnes * (127 - lo)) & (kOnes * 128);
}

// Eight hex digits as a little-endian word (first digit in the low byte) → the four bytes
// they spell (first byte in the low byte); false if any is not a hex digit.
bool four_hex_bytes(std::uint64_t w, std::uint32_t& out) noexcept {
  const std::uint64_t lower = w | (kOnes * 0x20);  // 'A'-'F' → 'a'-'f'; digits stay
  const std::uint64_t ok = bytes_between(lower, '0' - 1, '9' + 1) | bytes_between(lower, 'a' - 1, 'f' + 1);
  if ((ok & ~w) != kOnes * 128) return false;  // ~w: bytes >= 0x80 are not digits either
  // Values: a digit's low nibble, +9 for letters (bit 6 set).
  const std::uint64_t v = (w & (kOnes * 0x0F)) + ((w >> 6) & kOnes) * 9;
  // Byte pairs (high digit first) → one byte per 16-bit lane → four consecutive bytes.
  std::uint64_t x = ((v & 0x00FF00FF00FF00FFull) << 4) | ((v >> 8) & 0x00FF00FF00FF00FFull);
  x = (x | (x >> 8)) & 0x0000FFFF0000FFFFull;
  x = (x | (x >> 16)) & 0xFFFFFFFFull;
  out = static_cast<std::uint32_t>(x);
  return true;
}

// int64 nanoseconds reach 2262-04-11: later stamps cannot be represented.
constexpr std::int64_t kMaxSeconds = 9223372035;

// Read size: large reads, few refills; the buffer stays in a core's L2 cache.
constexpr std::size_t kReadBuffer = std::size_t{1} << 18;
// The fixed-layout path reads at most this many bytes of a line ("(" 10 digits "." 6 digits
// ") ", a name field of up to kFastNameField, " ", 8 id digits, "#", 16 data digits, "\n").
constexpr std::size_t kFastNameField = 32;
constexpr std::size_t kFastWindow = 20 + kFastNameField + 1 + 9 + 16 + 1 + 16;

// isspace() without the locale: the separators sscanf's ' ' directive skips.
bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Interface names are printable ASCII (no blanks): anything else is not a name a
// program can show or match (and a non-UTF-8 byte would not survive into Python).
bool is_name_char(char c) noexcept { return c > ' ' && c < 0x7F; }

// Reads hex bytes with optional '.' separators from `s` (whole view) into data.
LineStatus parse_data(std::string_view s, std::uint8_t* data, unsigned max_len, std::uint8_t& length) noexcept {
  unsigned n = 0;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= s.size()) return LineStatus::bad_data;  // odd number of digits
    const int hi = nibble(s[i]), lo = nibble(s[i + 1]);
    if (hi < 0 || lo < 0) return LineStatus::bad_data;
    if (n >= max_len) return LineStatus::bad_data;
    data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  length = static_cast<std::uint8_t>(n);
  return LineStatus::frame;
}

// "_<hex>" raw DLC suffix: only 9..F and only on an 8-byte classic frame.
LineStatus parse_raw_dlc(std::string_view s, std::uint8_t length, std::uint8_t& raw_dlc) noexcept {
  if (s.size() != 2 || s[0] != '_') return LineStatus::bad_raw_dlc;
  const int v = nibble(s[1]);
  if (v < 9 || length != 8) return LineStatus::bad_raw_dlc;
  raw_dlc = static_cast<std::uint8_t>(v);
  return LineStatus::frame;
}

bool parse_u32(std::string_view s, std::uint32_t& out) noexcept {
  if (s.empty() || s.size() > 10) return false;
  std::uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<unsigned>(c - '0');
  }
  if (v > 0xFFFFFFFFull) return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}

CandumpRecord parse_dropcount(std::string_view line) noexcept {
  // DROPCOUNT: dropped %u CAN frame%s on '%s' socket (total drops %u)
  CandumpRecord r;
  r.status = LineStatus::bad_dropcount;
  constexpr std::string_view head = "DROPCOUNT: dropped ";
  if (line.substr(0, head.size()) != head) return r;
  line.remove_prefix(head.size());
  const auto sp = line.find(' ');
  if (sp == std::string_view::npos || !parse_u32(line.substr(0, sp), r.dropped)) return r;
  line.remove_prefix(sp);
  std::string_view frames = r.dropped > 1 ? " CAN frames on '" : " CAN frame on '";
  if (line.substr(0, frames.size()) != frames) return r;
  line.remove_prefix(frames.size());
  const auto q = line.find('\'');
  if (q == std::string_view::npos || q == 0) return r;
  r.interface = line.substr(0, q);
  line.remove_prefix(q);
  constexpr std::string_view mid = "' socket (total drops ";
  if (line.substr(0, mid.size()) != mid) return r;
  line.remove_prefix(mid.size());
  if (line.empty() || line.back() != ')') return r;
  line.remove_suffix(1);
  if (!parse_u32(line, r.total_dropped)) return r;
  r.status = LineStatus::dropcount;
  return r;
}

}  // namespace

const char* to_string(LineStatus status) noexcept {
  switch (status) {
    case LineStatus::frame: return "frame";
    case LineStatus::dropcount: return "dropcount";
    case LineStatus::blank: return "blank";
    case LineStatus::bad_timestamp: return "bad time stamp";
    case LineStatus::bad_interface: return "missing interface name";
    case LineStatus::bad_id: return "bad CAN id";
    case LineStatus::bad_data: return "bad data bytes";
    case LineStatus::bad_remote: return "bad remote frame length";
    case LineStatus::bad_raw_dlc: return "bad raw DLC suffix";
    case LineStatus::bad_dropcount: return "bad DROPCOUNT line";
    case LineStatus::trailing_garbage: return "unexpected text after the frame";
    case LineStatus::line_too_long: return "line too long";
    case LineStatus::comment: return "comment";
    case LineStatus::nul_byte: return "NUL byte in the line (binary data?)";
  }
  return "unknown";
}

LineStatus parse_frame_text(std::string_view s, Frame& f) noexcept {
  f = Frame{};
  const auto hash = s.find('#');
  if (hash != 3 && hash != 8) return LineStatus::bad_id;
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = nibble(s[i]);
    if (v < 0) return LineStatus::bad_id;
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  bool error = false;
  if (hash == 3) {
    if (id > kStandardIdMask) return LineStatus::bad_id;
  } else {
    if (id & 0xC0000000u) return LineStatus::bad_id;  // RTR/EFF flag bits are not id digits
    if (id & 0x20000000u) {
      error = true;  // CAN_ERR_FLAG: the remaining bits are the error class
      id &= kExtendedIdMask;
    } else {
      f.extended = true;
    }
  }
  f.id = id;
  std::string_view rest = s.substr(hash + 1);
  if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
    if (error) return LineStatus::bad_remote;
    f.kind = FrameKind::remote;
    rest.remove_prefix(1);
    if (!rest.empty() && rest[0] != '_') {
      const int v = nibble(rest[0]);
      if (v < 0 || v > 8) return LineStatus::bad_remote;
      f.length = static_cast<std::uint8_t>(v);
      rest.remove_prefix(1);
    }
    if (!rest.empty()) return parse_raw_dlc(rest, f.length, f.raw_dlc);
    return LineStatus::frame;
  }
  if (!rest.empty() && rest[0] == '#') {
    if (error) return LineStatus::bad_data;
    if (rest.size() < 2) return LineStatus::bad_data;
    const int flags = nibble(rest[1]);
    if (flags < 0) return LineStatus::bad_data;
    f.fd = true;
    f.fd_flags = static_cast<std::uint8_t>(flags);
    const auto st = parse_data(rest.substr(2), f.data.data(), kFdMaxLength, f.length);
    if (st != LineStatus::frame) return st;
    return is_valid_fd_length(f.length) ? LineStatus::frame : LineStatus::bad_data;
  }
  if (error) f.kind = FrameKind::error;
  const auto us = rest.find('_');
  const auto st = parse_data(rest.substr(0, us), f.data.data(), kClassicMaxLength, f.length);
  if (st != LineStatus::frame) return st;
  if (us != std::string_view::npos) return parse_raw_dlc(rest.substr(us), f.length, f.raw_dlc);
  return LineStatus::frame;
}

CandumpRecord parse_candump_line(std::string_view line) noexcept {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  CandumpRecord r;
  std::size_t i = 0;
  while (i < line.size() && is_space(line[i])) ++i;
  if (i == line.size()) return r;  // blank
  if (line[i] == '#') {
    r.status = LineStatus::comment;
    return r;
  }
  if (line.compare(i, 11, "DROPCOUNT: ") == 0) return parse_dropcount(line.substr(i));
  r.status = LineStatus::bad_timestamp;
  if (line[i] != '(') return r;
  ++i;
  std::int64_t sec = 0;
  std::size_t digits = 0;
  for (; i < line.size() && line[i] >= '0' && line[i] <= '9'; ++i, ++digits) {
    if (digits >= 10) return r;
    sec = sec * 10 + (line[i] - '0');
  }
  if (digits == 0 || sec > kMaxSeconds || i >= line.size() || line[i] != '.') return r;
  ++i;
  std::int64_t frac = 0;
  std::size_t frac_digits = 0;
  for (; i < line.size() && line[i] >= '0' && line[i] <= '9'; ++i, ++frac_digits) {
    if (frac_digits >= 9) return r;
    frac = frac * 10 + (line[i] - '0');
  }
  if (frac_digits == 0 || i >= line.size() || line[i] != ')') return r;
  for (std::size_t k = frac_digits; k < 9; ++k) frac *= 10;
  ++i;
  // Blanks, then the name. candump right-aligns names to a common width after ") ": the
  // width kept for writing counts the padding after that first separator.
  r.status = LineStatus::bad_interface;
  if (i >= line.size() || !is_space(line[i])) return r;
  ++i;
  const std::size_t field_start = i;
  while (i < line.size() && is_space(line[i])) ++i;
  const std::size_t name_start = i;
  while (i < line.size() && !is_space(line[i])) {
    if (!is_name_char(line[i])) return r;
    ++i;
  }
  if (i == name_start || i >= line.size()) return r;
  r.interface = line.substr(name_start, i - name_start);
  const std::size_t width = i - field_start;
  if (width > 255) return r;
  r.interface_width = static_cast<std::uint8_t>(width);
  while (i < line.size() && is_space(line[i])) ++i;
  if (i >= line.size()) return r;  // a name and no frame
  const std::size_t frame_start = i;
  while (i < line.size() && !is_space(line[i])) ++i;
  const std::string_view frame_text = line.substr(frame_start, i - frame_start);
  while (i < line.size() && is_space(line[i])) ++i;
  if (i < line.size()) {
    // " R"/" T" direction trailer (candump -x); any other text is ignored, as canplayer does.
    std::size_t j = i + 1;
    while (j < line.size() && is_space(line[j])) ++j;
    if (j == line.size() && (line[i] == 'R' || line[i] == 'T')) r.direction = line[i];
  }
  r.status = parse_frame_text(frame_text, r.frame);
  if (r.status != LineStatus::frame) return r;
  r.frame.t_ns = sec * 1000000000 + frac;
  r.frame.clock = ClockDomain::file;
  return r;
}

std::size_t format_frame_text(const Frame& f, char* buf, std::size_t size) noexcept {
  if (size < 160) return 0;
  std::size_t n = 0;
  auto hex = [&](std::uint32_t v, int digits) {
    for (int k = digits - 1; k >= 0; --k) buf[n++] = kHexUpper[(v >> (4 * k)) & 0xF];
  };
  if (f.kind == FrameKind::error) {
    if (f.fd || f.length > 8 || f.id > kExtendedIdMask) return 0;
    hex(f.id | 0x20000000u, 8);
  } else if (f.extended) {
    if (f.id > kExtendedIdMask) return 0;
    hex(f.id, 8);
  } else {
    if (f.id > kStandardIdMask) return 0;
    hex(f.id, 3);
  }
  buf[n++] = '#';
  if (f.kind == FrameKind::remote) {
    if (f.fd || f.length > 8) return 0;
    buf[n++] = 'R';
    if (f.length) buf[n++] = static_cast<char>('0' + f.length);
  } else if (f.fd) {
    if (!is_valid_fd_length(f.length) || f.fd_flags > 0xF) return 0;
    buf[n++] = '#';
    buf[n++] = kHexUpper[f.fd_flags];
    for (unsigned k = 0; k < f.length; ++k) hex(f.data[k], 2);
  } else {
    if (f.length > 8) return 0;
    for (unsigned k = 0; k < f.length; ++k) hex(f.data[k], 2);
  }
  if (!f.fd && f.raw_dlc) {
    if (f.length != 8 || f.raw_dlc < 9 || f.raw_dlc > 15) return 0;
    buf[n++] = '_';
    buf[n++] = kHexUpper[f.raw_dlc];
  }
  buf[n] = '\0';
  return n;
}

std::size_t format_candump_line(const Frame& f, std::string_view interface, unsigned width, char direction,
                                char* buf, std::size_t size) noexcept {
  if (f.t_ns < 0 || interface.empty() || interface.size() > 255 || width > 255) return 0;
  const std::size_t name_field = width > interface.size() ? width : interface.size();
  if (size < 40 + name_field + 160) return 0;
  // "(%010lld.%06lld) " without snprintf: seconds zero-padded to ten digits, then microseconds.
  const std::int64_t sec = f.t_ns / 1000000000;
  std::int64_t usec = (f.t_ns % 1000000000) / 1000;
  char digits[20];
  const auto sec_end = std::to_chars(digits, digits + sizeof digits, sec).ptr;
  const auto sec_len = static_cast<std::size_t>(sec_end - digits);
  std::size_t pos = 0;
  buf[pos++] = '(';
  for (std::size_t k = sec_len; k < 10; ++k) buf[pos++] = '0';
  std::memcpy(buf + pos, digits, sec_len);
  pos += sec_len;
  buf[pos++] = '.';
  for (int k = 5; k >= 0; --k, usec /= 10) buf[pos + static_cast<std::size_t>(k)] = static_cast<char>('0' + usec % 10);
  pos += 6;
  buf[pos++] = ')';
  buf[pos++] = ' ';
  for (std::size_t k = interface.size(); k < name_field; ++k) buf[pos++] = ' ';
  std::memcpy(buf + pos, interface.data(), interface.size());
  pos += interface.size();
  buf[pos++] = ' ';
  const std::size_t m = format_frame_text(f, buf + pos, size - pos);
  if (m == 0) return 0;
  pos += m;
  if (direction == 'R' || direction == 'T') {
    buf[pos++] = ' ';
    buf[pos++] = direction;
  }
  buf[pos++] = '\n';
  buf[pos] = '\0';
  return pos;
}

CandumpParseError::CandumpParseError(std::string path, std::uint64_t line, LineStatus status)
    : std::runtime_error(path + ":" + std::to_string(line) + ": " + to_string(status)), line_(line),
      status_(status) {}

CandumpReader::CandumpReader(const std::string& path, CandumpReaderOptions options)
    : path_(path), options_(options), buf_(kReadBuffer) {
  // gzopen reads plain files transparently, so one path serves both.
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz) {
    throw std::invalid_argument("candump log '" + path + "': cannot open: " + std::strerror(errno));
  }
  gzbuffer(gz, 1 << 17);
  gz_ = gz;
}

CandumpReader::~CandumpReader() {
  if (gz_) gzclose(static_cast<gzFile>(gz_));
}

std::uint8_t CandumpReader::add_interface(std::string_view name) { return bus_index(name); }

std::uint8_t CandumpReader::bus_index(std::string_view name) {
  for (std::size_t k = 0; k < interfaces_.size(); ++k) {
    if (interfaces_[k] == name) return static_cast<std::uint8_t>(k);
  }
  if (interfaces_.size() >= 255) {
    throw std::invalid_argument("candump log '" + path_ + "': more than 255 interfaces");
  }
  interfaces_.emplace_back(name);
  return static_cast<std::uint8_t>(interfaces_.size() - 1);
}

void CandumpReader::fill() {
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  auto* gz = static_cast<gzFile>(gz_);
  const int n = gzread(gz, buf_.data() + end_, static_cast<unsigned>(buf_.size() - end_));
  if (n > 0) {
    end_ += static_cast<std::size_t>(n);
    return;
  }
  eof_ = true;
  if (n < 0) {
    read_error_ = ReadError::failed;
  } else {
    int err = 0;
    gzerror(gz, &err);
    if (err != Z_OK && err != Z_STREAM_END) read_error_ = ReadError::incomplete;
  }
}

bool CandumpReader::next_line(std::string_view& line, bool& too_long) {
  auto* gz = static_cast<gzFile>(gz_);
  too_long = false;
  for (;;) {
    // Lines are cut at '\n' only (a NUL is an ordinary byte here, found later).
    const char* start = buf_.data() + begin_;
    const auto* nl = static_cast<const char*>(std::memchr(start, '\n', end_ - begin_));
    if (nl) {
      const std::size_t len = static_cast<std::size_t>(nl - start) + 1;
      begin_ += len;
      too_long = len > kMaxCandumpLine;
      line = std::string_view(start, len);
      return true;
    }
    if (end_ - begin_ >= kMaxCandumpLine) {
      // Longer than any valid line: drop it up to its newline, one bad line.
      too_long = true;
      begin_ = end_ = 0;
      for (;;) {
        const int n = eof_ ? 0 : gzread(gz, buf_.data(), static_cast<unsigned>(buf_.size()));
        if (n <= 0) {
          eof_ = true;
          line = std::string_view();
          return true;
        }
        const auto* p = static_cast<const char*>(std::memchr(buf_.data(), '\n', static_cast<std::size_t>(n)));
        if (p) {
          begin_ = static_cast<std::size_t>(p - buf_.data()) + 1;
          end_ = static_cast<std::size_t>(n);
          line = std::string_view();
          return true;
        }
      }
    }
    if (eof_) {
      if (read_error_ != ReadError::none) {
        const ReadError error = read_error_;
        read_error_ = ReadError::none;  // reported once
        ++stats_.bad_lines;
        if (error == ReadError::failed) {
          // A corrupt gzip stream: the partial line before it is dropped, the file ends here.
          int err = 0;
          const char* msg = gzerror(gz, &err);
          begin_ = end_ = 0;
          if (options_.strict) throw std::runtime_error("candump log '" + path_ + "': " + msg);
          return false;
        }
        // A truncated gzip stream is a bad last line, not a crash.
        if (options_.strict) throw std::runtime_error("candump log '" + path_ + "': read failed");
      }
      if (begin_ == end_) return false;
      line = std::string_view(start, end_ - begin_);  // last line without a newline
      begin_ = end_;
      return true;
    }
    fill();
  }
}

void CandumpReader::remember_bus(std::size_t bus) noexcept {
  last_bus_ = bus;
  const std::string& name = interfaces_[bus];
  last_name_size_ = name.size() <= kFastNameField ? name.size() : 0;
  last_name_word_ = 0;
  for (std::size_t k = name.size() < 8 ? name.size() : 8; k-- > 0;) {
    last_name_word_ = last_name_word_ << 8 | static_cast<unsigned char>(name[k]);
  }
  last_name_mask_ = name.size() >= 8 ? ~0ull : (1ull << (8 * name.size())) - 1;
}

std::size_t CandumpReader::parse_fixed_layout(const char* p, CandumpRecord& r) {
  if (p[0] != '(' || p[11] != '.' || p[18] != ')' || p[19] != ' ') return 0;
  const std::uint64_t sec8 = load_le64(p + 1);
  const std::uint64_t frac6 = (load_le64(p + 12) << 16) | 0x3030u;  // "00" and the six fraction digits
  if (!all_digits(sec8) || !is_digit(p[9]) || !is_digit(p[10]) || !all_digits(frac6)) return 0;
  const std::int64_t sec = std::int64_t{eight_digits(sec8)} * 100 + (p[9] - '0') * 10 + (p[10] - '0');
  if (sec > kMaxSeconds) return 0;
  // The name field: blanks, then the name; its width counts from after ") ".
  std::size_t q = 20;
  while (p[q] == ' ' && q < 20 + kFastNameField) ++q;
  const std::size_t name_start = q;
  bool known = false;
  if (last_name_size_ != 0 && q + last_name_size_ <= 20 + kFastNameField && p[q + last_name_size_] == ' ') {
    if (last_name_size_ <= 8) {
      known = ((load_le64(p + q) ^ last_name_word_) & last_name_mask_) == 0;  // one compare
    } else {
      const std::string& last = interfaces_[last_bus_];
      known = std::memcmp(p + q, last.data(), last.size()) == 0;
    }
    if (known) q += last_name_size_;
  }
  if (!known) {
    while (q < 20 + kFastNameField && is_name_char(p[q])) ++q;
    if (q == name_start || p[q] != ' ') return 0;
  }
  const std::size_t width = q - 20;
  const char* f = p + q + 1;
  std::uint32_t id = 0;
  bool extended = false;
  const char* d = nullptr;
  if (f[3] == '#') {
    const std::uint32_t a = hex_value(f[0]), b = hex_value(f[1]), c = hex_value(f[2]);
    if ((a | b | c) & kNotHex) return 0;
    id = a << 8 | b << 4 | c;
    if (id > kStandardIdMask) return 0;
    d = f + 4;
  } else {
    std::uint32_t bad = 0;
    for (int k = 0; k < 8; ++k) {
      const std::uint32_t h = hex_value(f[k]);
      bad |= h;
      id = id << 4 | (h & 0xFu);
    }
    // Error frames (CAN_ERR_FLAG) and flag bits go to the general parser.
    if ((bad & kNotHex) || f[8] != '#' || (id & 0xE0000000u)) return 0;
    extended = true;
    d = f + 9;
  }
  std::uint8_t bytes[8] = {};
  unsigned n = 0;
  std::uint32_t first = 0, second = 0;
  if (d[16] == '\n' && four_hex_bytes(load_le64(d), first) && four_hex_bytes(load_le64(d + 8), second)) {
    // Eight bytes, the usual case: sixteen digits at once.
    for (int k = 0; k < 4; ++k) {
      bytes[k] = static_cast<std::uint8_t>(first >> (8 * k));
      bytes[k + 4] = static_cast<std::uint8_t>(second >> (8 * k));
    }
    n = 8;
    d += 16;
  } else {
    for (; n < 8 && *d != '\n'; ++n, d += 2) {
      const std::uint8_t hi = hex_value(d[0]), lo = hex_value(d[1]);
      if ((hi | lo) & kNotHex) return 0;  // also '.', 'R', '#', '_', blanks, '\r', an odd digit
      bytes[n] = static_cast<std::uint8_t>(hi << 4 | lo);
    }
    if (*d != '\n') return 0;
  }
  const std::string_view name(p + name_start, q - name_start);
  if (!known) remember_bus(bus_index(name));  // registered only for a frame line
  r.status = LineStatus::frame;
  Frame& fr = r.frame;
  fr.t_ns = sec * 1000000000 + std::int64_t{eight_digits(frac6)} * 1000;
  fr.id = id;
  fr.kind = FrameKind::data;
  fr.extended = extended;
  fr.fd = false;
  fr.fd_flags = 0;
  fr.length = static_cast<std::uint8_t>(n);
  fr.raw_dlc = 0;
  fr.bus = static_cast<std::uint8_t>(last_bus_);
  fr.local = false;
  fr.clock = ClockDomain::file;
  // The payload, then zeros to byte 63: eight plain stores, written out (as a memset or a
  // loop, GCC makes `rep stos` of them, a third of this function's time).
  std::uint8_t* out = fr.data.data();
  const std::uint64_t zero = 0;
  std::memcpy(out, bytes, 8);
  std::memcpy(out + 8, &zero, 8);
  std::memcpy(out + 16, &zero, 8);
  std::memcpy(out + 24, &zero, 8);
  std::memcpy(out + 32, &zero, 8);
  std::memcpy(out + 40, &zero, 8);
  std::memcpy(out + 48, &zero, 8);
  std::memcpy(out + 56, &zero, 8);
  static_assert(kFdMaxLength == 64, "the stores above clear a 64-byte payload");
  r.interface = name;
  r.interface_width = static_cast<std::uint8_t>(width);
  r.direction = 0;
  r.dropped = r.total_dropped = 0;
  return static_cast<std::size_t>(d + 1 - p);
}

bool CandumpReader::next(CandumpRecord& record) {
  for (;;) {
    // Most lines take the fixed-layout path; it needs kFastWindow bytes in view.
    if (end_ - begin_ < kFastWindow && !eof_) fill();
    if (end_ - begin_ >= kFastWindow) {
      if (const std::size_t len = parse_fixed_layout(buf_.data() + begin_, record)) {
        begin_ += len;
        ++stats_.lines;
        ++stats_.frames;
        if (record.frame.t_ns < last_t_ns_) ++stats_.time_reversals;
        last_t_ns_ = record.frame.t_ns;
        return true;
      }
    }
    std::string_view text;
    bool too_long = false;
    if (!next_line(text, too_long)) return false;
    ++stats_.lines;
    LineStatus status;
    if (too_long) {
      status = LineStatus::line_too_long;
      record = CandumpRecord{};
    } else if (std::memchr(text.data(), '\0', text.size())) {
      status = LineStatus::nul_byte;
      record = CandumpRecord{};
    } else {
      record = parse_candump_line(text);
      status = record.status;
    }
    if (status == LineStatus::blank) continue;
    if (status == LineStatus::comment) {
      ++stats_.comment_lines;
      continue;
    }
    if (status != LineStatus::frame && status != LineStatus::dropcount) {
      ++stats_.bad_lines;
      if (options_.strict) throw CandumpParseError(path_, stats_.lines, status);
      if (errors_.size() < options_.max_kept_errors) errors_.push_back({stats_.lines, status});
      continue;
    }
    if (status == LineStatus::dropcount) {
      ++stats_.dropcount_lines;
      stats_.kernel_drops += record.dropped;
      return true;
    }
    record.frame.bus = bus_index(record.interface);
    remember_bus(record.frame.bus);
    ++stats_.frames;
    if (record.frame.kind == FrameKind::error) ++stats_.error_frames;
    if (record.frame.t_ns < last_t_ns_) ++stats_.time_reversals;
    last_t_ns_ = record.frame.t_ns;
    return true;
  }
}

CandumpWriter::CandumpWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::invalid_argument("candump log '" + path + "': cannot create: " + std::strerror(errno));
}

CandumpWriter::~CandumpWriter() {
  if (file_) std::fclose(file_);
}

bool CandumpWriter::write(const Frame& frame, std::string_view interface, unsigned width, char direction) noexcept {
  char buf[640];
  const std::size_t n = format_candump_line(frame, interface, width, direction, buf, sizeof buf);
  return n != 0 && file_ && std::fwrite(buf, 1, n, file_) == n;
}

bool CandumpWriter::write_dropcount(std::uint32_t dropped, std::string_view interface, std::uint32_t total) noexcept {
  if (!file_ || interface.size() > 255) return false;
  return std::fprintf(file_, "DROPCOUNT: dropped %u CAN frame%s on '%.*s' socket (total drops %u)\n", dropped,
                      dropped > 1 ? "s" : "", static_cast<int>(interface.size()), interface.data(), total) > 0;
}

void CandumpWriter::close() {
  if (file_) {
    const bool ok = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok) throw std::runtime_error("candump log '" + path_ + "': write failed");
  }
}

}  // namespace tyrefric::can
