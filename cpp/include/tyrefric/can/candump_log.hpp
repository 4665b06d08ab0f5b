#pragma once
// candump log files: the text format of can-utils (`candump -l`, `canplayer -I`), one
// record per line, as defined by can-utils' lib.h:
//
//   (1436509052.249713) can0 123#DEADBEEF          classic, 11-bit id, 4 bytes
//   (1436509052.249713) can0 12345678#R5           29-bit id, remote frame, length 5
//   (1436509052.249713) can0 123#1122334455667788_E  length 8 with raw DLC 14 (len8_dlc)
//   (1436509052.249713) can0 123##3112233          CAN FD, flags nibble 3 (BRS|ESI), 3 bytes
//   (1436509052.249713) can0 20000080#0000000000000000  error frame (CAN_ERR_FLAG set)
//   (1436509052.249713)  can0 ...                  names right-aligned to a common width
//   DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 7)
//
// Data bytes may be separated by '.'; an optional trailing " R"/" T" (rx/tx, candump -x)
// is kept. Fields are separated by any run of blanks (spaces, tabs), and text after the
// frame is ignored, as canplayer's sscanf("(%llu.%llu) %s %s") does; lines whose first
// non-blank character is '#' are comments. Reading is streaming and tolerant: a bad line
// is counted with its line number and skipped, unless the reader is strict. gzip-compressed
// files are read transparently. Writing reproduces can-utils' own output byte for byte.
// CAN XL lines are not supported (reported as bad lines). docs/can.md lists every
// difference from can-utils and python-can.
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tyrefric/can/frame.hpp"

namespace tyrefric::can {

// Outcome of parsing one line (numbering is stable).
enum class LineStatus : std::uint8_t {
  frame = 0,           // a frame line
  dropcount = 1,       // a DROPCOUNT line
  blank = 2,           // empty or whitespace-only: ignored, not an error
  bad_timestamp = 3,   // missing or malformed "(sec.frac)"
  bad_interface = 4,   // missing interface name
  bad_id = 5,          // id not 3 or 8 hex digits, or out of range
  bad_data = 6,        // bad hex, odd digit count, too many bytes, bad FD length
  bad_remote = 7,      // malformed R<len>
  bad_raw_dlc = 8,     // malformed _<dlc> suffix
  bad_dropcount = 9,   // malformed DROPCOUNT line
  trailing_garbage = 10,  // reserved: text after the frame is ignored (as canplayer does)
  line_too_long = 11,
  comment = 12,           // first non-blank character '#': ignored, not an error
  nul_byte = 13,          // a NUL byte in the line (binary data, not a text log)
};

const char* to_string(LineStatus status) noexcept;

// One parsed line.
struct CandumpRecord {
  LineStatus status = LineStatus::blank;
  Frame frame;                        // valid when status == frame (clock = file)
  std::string_view interface;         // points into the parsed line (frame / dropcount)
  std::uint8_t interface_width = 0;   // width of the right-aligned name field as written
  char direction = 0;                 // 'R', 'T' or 0 (no trailer)
  std::uint32_t dropped = 0;          // DROPCOUNT: frames dropped since the last report
  std::uint32_t total_dropped = 0;    // DROPCOUNT: total so far
};

// Parse one line (without or with its '\n'). noexcept, no allocation; the record's
// interface view refers to `line`.
CandumpRecord parse_candump_line(std::string_view line) noexcept;

// Parse just the frame part ("123#DEADBEEF"); returns LineStatus::frame on success.
LineStatus parse_frame_text(std::string_view text, Frame& out) noexcept;

// Format the frame part as can-utils' sprint_canframe does (upper-case hex, no
// separators). Returns the number of characters written (buffer >= 160 bytes is always
// enough), or 0 if the frame cannot be represented (e.g. invalid length).
std::size_t format_frame_text(const Frame& frame, char* buffer, std::size_t size) noexcept;

// A whole log line, '\n'-terminated: "(%010llu.%06llu) %*s %s". `interface_width` is the
// field width the name is right-aligned to (0 = the name's own length). Time stamps
// below 0 cannot be written (returns 0). Sub-microsecond digits are truncated.
std::size_t format_candump_line(const Frame& frame, std::string_view interface, unsigned interface_width,
                                char direction, char* buffer, std::size_t size) noexcept;

struct LineError {
  std::uint64_t line = 0;  // 1-based line number
  LineStatus status = LineStatus::blank;
};

struct CandumpStats {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t dropcount_lines = 0;
  std::uint64_t kernel_drops = 0;     // sum of DROPCOUNT "dropped"
  std::uint64_t bad_lines = 0;
  std::uint64_t time_reversals = 0;   // frames stamped earlier than the previous frame
  std::uint64_t comment_lines = 0;    // '#' lines (ignored)
};

// Thrown by a strict reader on the first bad line.
class CandumpParseError : public std::runtime_error {
 public:
  CandumpParseError(std::string path, std::uint64_t line, LineStatus status);
  std::uint64_t line() const noexcept { return line_; }
  LineStatus status() const noexcept { return status_; }

 private:
  std::uint64_t line_;
  LineStatus status_;
};

struct CandumpReaderOptions {
  bool strict = false;               // throw CandumpParseError on the first bad line
  std::size_t max_kept_errors = 1000;  // line errors kept for reporting (all are counted)
};

// Lines longer than this are bad lines (line_too_long), whatever they hold.
constexpr std::size_t kMaxCandumpLine = 4096;

// Streaming reader over a file (plain or gzip). Each interface name gets a bus index in
// order of first appearance (or as registered with add_interface before reading), which
// is what Frame::bus holds.
class CandumpReader {
 public:
  explicit CandumpReader(const std::string& path, CandumpReaderOptions options = {});
  ~CandumpReader();
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;

  // Pre-assigns a bus index to an interface name; returns it.
  std::uint8_t add_interface(std::string_view name);

  // Next frame or DROPCOUNT record; false at end of file. Bad lines are skipped (counted)
  // or, when strict, thrown. The record's interface view stays valid until the next call.
  bool next(CandumpRecord& record);

  const std::vector<std::string>& interfaces() const noexcept { return interfaces_; }
  const CandumpStats& stats() const noexcept { return stats_; }
  const std::vector<LineError>& errors() const noexcept { return errors_; }

 private:
  std::uint8_t bus_index(std::string_view name);

  // The next '\n'-terminated line (or the unterminated last one) in buf_; false at end.
  bool next_line(std::string_view& line, bool& too_long);
  // Moves the unread bytes to the front of buf_ and reads behind them; sets eof_ at the end
  // of the input. A read error is kept in read_error_ and reported by next_line when the
  // lines read before it are used up.
  void fill();
  // The fixed layout candump -l writes, in one pass (see candump_log.cpp); the line's length
  // or 0, and then the general parser reads the line.
  std::size_t parse_fixed_layout(const char* p, CandumpRecord& record);

  enum class ReadError : std::uint8_t { none, failed, incomplete };

  std::string path_;
  CandumpReaderOptions options_;
  void* gz_ = nullptr;  // gzFile
  std::vector<char> buf_;  // read buffer, allocated once: lines are cut out of it in place
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
  ReadError read_error_ = ReadError::none;
  // The bus of the last frame line: its name (checked by the grammar) is the likely next one.
  void remember_bus(std::size_t bus) noexcept;
  std::size_t last_bus_ = SIZE_MAX;
  std::size_t last_name_size_ = 0;     // 0: nothing to compare with
  std::uint64_t last_name_word_ = 0;   // its first 8 characters as a little-endian word
  std::uint64_t last_name_mask_ = 0;   // the bytes of the word the name fills
  std::vector<std::string> interfaces_;
  std::vector<LineError> errors_;
  CandumpStats stats_;
  std::int64_t last_t_ns_ = INT64_MIN;
};

// Writes candump log lines to a file.
class CandumpWriter {
 public:
  explicit CandumpWriter(const std::string& path);
  ~CandumpWriter();
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  // false if the frame cannot be represented or the write failed.
  bool write(const Frame& frame, std::string_view interface, unsigned interface_width = 0,
             char direction = 0) noexcept;
  // "DROPCOUNT: dropped N CAN frame(s) on 'IF' socket (total drops T)".
  bool write_dropcount(std::uint32_t dropped, std::string_view interface, std::uint32_t total) noexcept;
  void close();

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace tyrefric::can
