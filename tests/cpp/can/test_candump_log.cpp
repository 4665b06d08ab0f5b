// candump log grammar (can-utils lib.h), tolerant reading, byte-exact round trip, gzip.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdio>
#include <array>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tyrefric/can/candump_log.hpp"

using namespace tyrefric::can;

namespace {

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "/" + name; }

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

TEST(CandumpLine, ClassicStandardFrame) {
  const auto r = parse_candump_line("(1436509052.249713) can0 123#DEADBEEF\n");
  ASSERT_EQ(r.status, LineStatus::frame);
  EXPECT_EQ(r.frame.t_ns, 1436509052249713000LL);
  EXPECT_EQ(r.frame.clock, ClockDomain::file);
  EXPECT_EQ(r.interface, "can0");
  EXPECT_EQ(r.frame.id, 0x123u);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.kind, FrameKind::data);
  ASSERT_EQ(r.frame.length, 4);
  EXPECT_EQ(r.frame.data[0], 0xDE);
  EXPECT_EQ(r.frame.data[3], 0xEF);
  EXPECT_EQ(r.frame.data[4], 0x00);
}

TEST(CandumpLine, ExtendedRemoteWithLength) {
  const auto r = parse_candump_line("(0000000001.000001) vcan10 12345678#R5");
  ASSERT_EQ(r.status, LineStatus::frame);
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x12345678u);
  EXPECT_EQ(r.frame.kind, FrameKind::remote);
  EXPECT_EQ(r.frame.length, 5);
  EXPECT_EQ(r.frame.t_ns, 1000001000LL);
}

TEST(CandumpLine, RawDlcSuffixOnlyOnEightBytes) {
  auto r = parse_candump_line("(1.000000) can0 123#1122334455667788_E");
  ASSERT_EQ(r.status, LineStatus::frame);
  EXPECT_EQ(r.frame.length, 8);
  EXPECT_EQ(r.frame.raw_dlc, 14);
  r = parse_candump_line("(1.000000) can0 123#R8_9");
  ASSERT_EQ(r.status, LineStatus::frame);
  EXPECT_EQ(r.frame.kind, FrameKind::remote);
  EXPECT_EQ(r.frame.raw_dlc, 9);
  EXPECT_EQ(parse_candump_line("(1.000000) can0 123#11223344_E").status, LineStatus::bad_raw_dlc);
  EXPECT_EQ(parse_candump_line("(1.000000) can0 123#1122334455667788_8").status, LineStatus::bad_raw_dlc);
}

TEST(CandumpLine, FdFrameFlagsAndSeparators) {
  const auto r = parse_candump_line("(1.5) can1 123##3.11.22.33.44.55.66.77.88.99.AA.BB.CC");
  ASSERT_EQ(r.status, LineStatus::frame);
  EXPECT_TRUE(r.frame.fd);
  EXPECT_EQ(r.frame.fd_flags, kFdBitRateSwitch | kFdErrorStateIndicator);
  EXPECT_EQ(r.frame.length, 12);
  EXPECT_EQ(r.frame.data[11], 0xCC);
  EXPECT_EQ(r.frame.t_ns, 1500000000LL);  // fraction "5" = 0.5 s
  // 9 bytes is not a CAN FD length.
  EXPECT_EQ(parse_candump_line("(1.5) can1 123##0112233445566778899").status, LineStatus::bad_data);
}

TEST(CandumpLine, ErrorFrame) {
  const auto r = parse_candump_line("(1.000000) can0 20000080#0000000000000000");
  ASSERT_EQ(r.status, LineStatus::frame);
  EXPECT_EQ(r.frame.kind, FrameKind::error);
  EXPECT_EQ(r.frame.id, 0x80u);  // CAN_ERR_BUSERROR
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.length, 8);
}

TEST(CandumpLine, PaddedInterfaceAndDirection) {
  const auto r = parse_candump_line("(1.000000)  can0 123# T");
  ASSERT_EQ(r.status, LineStatus::frame);
  EXPECT_EQ(r.interface, "can0");
  EXPECT_EQ(r.interface_width, 5);
  EXPECT_EQ(r.direction, 'T');
  EXPECT_EQ(r.frame.length, 0);
}

TEST(CandumpLine, Dropcount) {
  auto r = parse_candump_line("DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 7)");
  ASSERT_EQ(r.status, LineStatus::dropcount);
  EXPECT_EQ(r.dropped, 3u);
  EXPECT_EQ(r.total_dropped, 7u);
  EXPECT_EQ(r.interface, "can0");
  r = parse_candump_line("DROPCOUNT: dropped 1 CAN frame on 'can1' socket (total drops 1)");
  EXPECT_EQ(r.status, LineStatus::dropcount);
  EXPECT_EQ(parse_candump_line("DROPCOUNT: dropped x CAN frames").status, LineStatus::bad_dropcount);
}

TEST(CandumpLine, BadLinesAreClassified) {
  EXPECT_EQ(parse_candump_line("   ").status, LineStatus::blank);
  EXPECT_EQ(parse_candump_line("1.0 can0 123#00").status, LineStatus::bad_timestamp);
  EXPECT_EQ(parse_candump_line("(1.) can0 123#00").status, LineStatus::bad_timestamp);
  EXPECT_EQ(parse_candump_line("(1.0)").status, LineStatus::bad_interface);
  EXPECT_EQ(parse_candump_line("(1.0) can0 1234#00").status, LineStatus::bad_id);
  EXPECT_EQ(parse_candump_line("(1.0) can0 800#00").status, LineStatus::bad_id);        // > 0x7FF
  EXPECT_EQ(parse_candump_line("(1.0) can0 40000000#00").status, LineStatus::bad_id);   // RTR bit
  EXPECT_EQ(parse_candump_line("(1.0) can0 123#0G").status, LineStatus::bad_data);
  EXPECT_EQ(parse_candump_line("(1.0) can0 123#001").status, LineStatus::bad_data);     // odd digits
  EXPECT_EQ(parse_candump_line("(1.0) can0 123#112233445566778899").status, LineStatus::bad_data);
  EXPECT_EQ(parse_candump_line("(1.0) can0 123#R9").status, LineStatus::bad_remote);
}

// canplayer reads a line with sscanf("(%llu.%llu) %s %s"): any run of blanks separates the
// fields and text after the frame is ignored; lib.c's parse_canframe reads the frame.
TEST(CandumpLine, BlanksAndTrailingTextAsCanplayer) {
  for (const char* line : {"(1.000000) can0 123#00 junk", "(1.000000)\tcan0\t123#00", "(1.000000) can0  123#00",
                           "(1.000000) can0 123#00 ", "(1.000000) can0 123#00\t\r\n", "  (1.000000) can0 123#00"}) {
    const auto r = parse_candump_line(line);
    ASSERT_EQ(r.status, LineStatus::frame) << line;
    EXPECT_EQ(r.interface, "can0") << line;
    EXPECT_EQ(r.frame.id, 0x123u) << line;
    EXPECT_EQ(r.frame.length, 1u) << line;
    EXPECT_EQ(r.direction, 0) << line;
  }
  EXPECT_EQ(parse_candump_line("(1.000000) can0 123#00 R ").direction, 'R');
  EXPECT_EQ(parse_candump_line("(1.000000) can0 123#00 Rx").direction, 0);
  EXPECT_EQ(parse_candump_line("# candump header").status, LineStatus::comment);
  EXPECT_EQ(parse_candump_line("  # indented comment").status, LineStatus::comment);
  EXPECT_EQ(parse_candump_line("(1.000000)can0 123#00").status, LineStatus::bad_interface);
  EXPECT_EQ(parse_candump_line("(1.000000) can0").status, LineStatus::bad_interface);
  EXPECT_EQ(parse_candump_line("(1.000000) can\xE9 123#00").status, LineStatus::bad_interface);  // not ASCII
}

// NUL bytes: the line holding one is one bad line; the lines around it are unaffected.
TEST(CandumpReader, NulBytesMakeOneBadLineEach) {
  const auto path = temp_path("nul.log");
  std::string text = "(1.000000) can0 123#00\n";
  text += '\0';  // line 2 starts with a NUL
  text += "(1.000001) can0 123#01\n(1.000002) can0 1";
  text += '\0';  // and line 3 holds one
  text += "23#02\n(1.000003) can0 123#03\n";
  write_text(path, text);
  CandumpReader reader(path);
  CandumpRecord r;
  std::vector<std::uint8_t> got;
  while (reader.next(r)) got.push_back(r.frame.data[0]);
  EXPECT_EQ(got, (std::vector<std::uint8_t>{0x00, 0x03}));
  EXPECT_EQ(reader.stats().lines, 4u);
  EXPECT_EQ(reader.stats().bad_lines, 2u);
  ASSERT_EQ(reader.errors().size(), 2u);
  EXPECT_EQ(reader.errors()[0].line, 2u);
  EXPECT_EQ(reader.errors()[0].status, LineStatus::nul_byte);
  EXPECT_EQ(reader.errors()[1].line, 3u);
}

// Comments are not errors, also not in strict mode; a log whose lines end in a blank reads.
TEST(CandumpReader, CommentsAndTrailingBlanksInStrictMode) {
  const auto path = temp_path("comments.log");
  write_text(path, "# recorded with candump -l\n(1.000000) can0 123#00 \n(1.000001) can0 123#01 \n");
  CandumpReader reader(path, {true, 10});
  CandumpRecord r;
  int frames = 0;
  while (reader.next(r)) ++frames;
  EXPECT_EQ(frames, 2);
  EXPECT_EQ(reader.stats().comment_lines, 1u);
  EXPECT_EQ(reader.stats().bad_lines, 0u);
}

// Lines far longer than the read buffer, and a file larger than it, come out right.
TEST(CandumpReader, LongFilesAndLinesAcrossBufferRefills) {
  const auto path = temp_path("big.log");
  std::string text;
  for (int k = 0; k < 20000; ++k) {
    char line[64];
    std::snprintf(line, sizeof line, "(%d.000000) can0 123#%02X\n", k, k & 0xFF);
    text += line;
    if (k == 7000) text += "(1.0) can0 123#" + std::string(700000, '0') + "\n";  // > the 256 kB buffer
  }
  write_text(path, text);
  CandumpReader reader(path);
  CandumpRecord r;
  int frames = 0;
  bool in_order = true;
  while (reader.next(r)) {
    in_order = in_order && r.frame.t_ns == static_cast<std::int64_t>(frames) * 1000000000 &&
               r.frame.data[0] == (frames & 0xFF);
    ++frames;
  }
  EXPECT_EQ(frames, 20000);
  EXPECT_TRUE(in_order);
  ASSERT_EQ(reader.errors().size(), 1u);
  EXPECT_EQ(reader.errors()[0].status, LineStatus::line_too_long);
  EXPECT_EQ(reader.errors()[0].line, 7002u);
}

TEST(CandumpFormat, MatchesCanUtilsSprintCanframe) {
  Frame f;
  f.id = 0x1F334455;
  f.extended = true;
  f.length = 2;
  f.data[0] = 0x0A, f.data[1] = 0xB0;
  f.t_ns = 12000123999;  // sub-microsecond digits are truncated, like candump's timeval
  char buf[640];
  ASSERT_GT(format_candump_line(f, "can0", 0, 0, buf, sizeof buf), 0u);
  EXPECT_STREQ(buf, "(0000000012.000123) can0 1F334455#0AB0\n");
  f = Frame{};
  f.id = 0x7F;
  f.kind = FrameKind::remote;
  EXPECT_GT(format_candump_line(f, "can0", 6, 0, buf, sizeof buf), 0u);
  EXPECT_STREQ(buf, "(0000000000.000000)   can0 07F#R\n");
  f.length = 8, f.raw_dlc = 0xC;
  format_frame_text(f, buf, sizeof buf);
  EXPECT_STREQ(buf, "07F#R8_C");
  f = Frame{};
  f.fd = true, f.fd_flags = 1, f.length = 1, f.data[0] = 0x5A;
  format_frame_text(f, buf, sizeof buf);
  EXPECT_STREQ(buf, "000##15A");
  f = Frame{};
  f.kind = FrameKind::error, f.id = 0x4, f.length = 8;
  format_frame_text(f, buf, sizeof buf);
  EXPECT_STREQ(buf, "20000004#0000000000000000");
  f.length = 9;
  EXPECT_EQ(format_frame_text(f, buf, sizeof buf), 0u);
}

// A file in can-utils' own output format (names padded to the longest, upper-case hex,
// 10.6 time stamps) must come back byte for byte.
const char* const kCanUtilsLog =
    "(1436509052.249713)  can0 123#DEADBEEF\n"
    "(1436509052.249800) vcan1 12345678#R5\n"
    "(1436509052.249900)  can0 123#1122334455667788_E\n"
    "(1436509052.250000) vcan1 0F0##3112233\n"
    "(1436509052.250100)  can0 20000080#0000000000000000\n"
    "DROPCOUNT: dropped 2 CAN frames on 'can0' socket (total drops 2)\n"
    "(1436509052.250200)  can0 7FF#\n"
    "(1436509052.250300) vcan1 1FFFFFFF#0102030405060708 R\n"
    "(1436509052.250400)  can0 001##000112233445566778899AABBCCDDEEFF00112233445566778899AABBCCDDEEFF"
    "00112233445566778899AABBCCDDEEFF00112233445566778899AABBCCDDEEFF\n";

TEST(CandumpReader, ByteExactRoundTrip) {
  const auto in = temp_path("roundtrip_in.log"), out = temp_path("roundtrip_out.log");
  write_text(in, kCanUtilsLog);
  {
    CandumpReader reader(in, {true, 100});
    CandumpWriter writer(out);
    CandumpRecord r;
    while (reader.next(r)) {
      if (r.status == LineStatus::dropcount) {
        ASSERT_TRUE(writer.write_dropcount(r.dropped, r.interface, r.total_dropped));
      } else {
        ASSERT_TRUE(writer.write(r.frame, r.interface, r.interface_width, r.direction));
      }
    }
    EXPECT_EQ(reader.stats().frames, 8u);
    EXPECT_EQ(reader.stats().error_frames, 1u);
    EXPECT_EQ(reader.stats().kernel_drops, 2u);
    ASSERT_EQ(reader.interfaces().size(), 2u);
    EXPECT_EQ(reader.interfaces()[1], "vcan1");
    writer.close();
  }
  EXPECT_EQ(read_text(out), kCanUtilsLog);
}

TEST(CandumpReader, TolerantCountsBadLinesWithLineNumbers) {
  const auto path = temp_path("tolerant.log");
  write_text(path,
             "(2.000000) can0 123#00\n"
             "(2.000001) can0 123#0\n"          // line 2: odd digit count
             "\n"                                // blank: ignored
             "garbage\n"                          // line 4
             "(1.000000) can0 124#01\n"          // time goes backwards: counted, kept
             "(2.5) can0 123#00");               // last line without newline
  CandumpReader reader(path);
  CandumpRecord r;
  int frames = 0;
  while (reader.next(r)) ++frames;
  EXPECT_EQ(frames, 3);
  EXPECT_EQ(reader.stats().bad_lines, 2u);
  EXPECT_EQ(reader.stats().time_reversals, 1u);
  ASSERT_EQ(reader.errors().size(), 2u);
  EXPECT_EQ(reader.errors()[0].line, 2u);
  EXPECT_EQ(reader.errors()[0].status, LineStatus::bad_data);
  EXPECT_EQ(reader.errors()[1].line, 4u);
  EXPECT_EQ(reader.errors()[1].status, LineStatus::bad_timestamp);
}

TEST(CandumpReader, StrictThrowsNamingFileAndLine) {
  const auto path = temp_path("strict.log");
  write_text(path, "(1.000000) can0 123#00\n(1.000001) can0 12#00\n");
  CandumpReader reader(path, {true, 10});
  CandumpRecord r;
  ASSERT_TRUE(reader.next(r));
  try {
    reader.next(r);
    FAIL() << "expected CandumpParseError";
  } catch (const CandumpParseError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(std::string(e.what()), path + ":2: bad CAN id");
  }
}

TEST(CandumpReader, OverlongLineIsSkipped) {
  const auto path = temp_path("long.log");
  write_text(path, "(1.000000) can0 123#" + std::string(10000, '0') + "\n(1.000001) can0 123#00\n");
  CandumpReader reader(path);
  CandumpRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.frame.t_ns, 1000001000LL);
  ASSERT_EQ(reader.errors().size(), 1u);
  EXPECT_EQ(reader.errors()[0].status, LineStatus::line_too_long);
}

TEST(CandumpReader, ReadsGzip) {
  const auto path = temp_path("log.gz");
  gzFile gz = gzopen(path.c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  gzputs(gz, kCanUtilsLog);
  gzclose(gz);
  CandumpReader reader(path);
  CandumpRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.frame.id, 0x123u);
  while (reader.next(r)) {
  }
  EXPECT_EQ(reader.stats().frames, 8u);
  EXPECT_EQ(reader.stats().bad_lines, 0u);
}

TEST(CandumpReader, MissingFileIsInvalidArgument) {
  try {
    CandumpReader reader("/nonexistent/x.log");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "candump log '/nonexistent/x.log': cannot open: No such file or directory");
  }
}

#include "tyrefric/can/candump_source.hpp"

TEST(CandumpSource, ReplaysFramesWithHealthPerBus) {
  const auto path = temp_path("source.log");
  write_text(path,
             "(1.000000) can1 123#01\n"
             "(1.000100) can0 124#02\n"
             "DROPCOUNT: dropped 4 CAN frames on 'can1' socket (total drops 4)\n"
             "bad line\n"
             "(1.000200) can1 20000040#0000000000000000\n");
  CandumpSource source(path, {"can0", "can1"});
  Frame frames[8];
  PollStatus status;
  ASSERT_EQ(source.poll(frames, 2, 0, status), 2u);
  EXPECT_EQ(frames[0].bus, 1);  // can1 was listed second
  EXPECT_EQ(frames[1].bus, 0);
  ASSERT_EQ(source.poll(frames, 8, 0, status), 1u);
  EXPECT_EQ(frames[0].kind, FrameKind::error);
  EXPECT_EQ(source.poll(frames, 8, 0, status), 0u);
  EXPECT_EQ(status, PollStatus::end_of_data);
  EXPECT_EQ(source.health(1).kernel_drops, 4u);
  EXPECT_EQ(source.health(1).bus_state.state(), BusState::bus_off);
  EXPECT_EQ(source.health(0).malformed, 1u);
  EXPECT_EQ(source.health(1).frames, 1u);
}

TEST(CandumpLine, TruncatedDropcountAndHugeTimestamp) {
  // Found by fuzz_candump: a "DROPCOUNT: " line shorter than the fixed text.
  EXPECT_EQ(parse_candump_line("DROPCOUNT: dropp").status, LineStatus::bad_dropcount);
  // int64 ns end in 2262: a later second count is a bad time stamp, not an overflow.
  EXPECT_EQ(parse_candump_line("(9223372036.000000) can0 123#00").status, LineStatus::bad_timestamp);
  EXPECT_EQ(parse_candump_line("(9223372035.999999) can0 123#00").status, LineStatus::frame);
}

namespace {

// A candump -l line of the fixed layout, or (mutate) one with a character replaced,
// inserted or removed: the reader's fast path must read every line exactly as
// parse_candump_line does, or leave it to it.
std::string random_line(std::mt19937_64& rng, bool mutate) {
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };
  const char* names[] = {"can0", "vcan10", "can1", "x", "a_long_interface_name_of_31_chr"};
  const char* hex = "0123456789ABCDEFabcdef";
  char head[40];
  std::snprintf(head, sizeof head, "(%010llu.%06llu) ", static_cast<unsigned long long>(rng() % 10000000000ull),
                static_cast<unsigned long long>(rng() % 1000000));
  std::string line = head;
  line += std::string(pick(4) == 0 ? pick(4) : 0, ' ');  // padding of right-aligned names
  line += names[pick(5)];
  line += ' ';
  const std::size_t id_digits = pick(3) == 0 ? 8 : 3;
  for (std::size_t k = 0; k < id_digits; ++k) line += hex[pick(id_digits == 8 && k == 0 ? 2 : 22)];
  line += '#';
  const std::size_t bytes = pick(10);  // 9: one byte too many
  for (std::size_t k = 0; k < 2 * bytes; ++k) line += hex[pick(22)];
  if (mutate) {
    const char pool[] = {'(', ')', '.', ' ', '\t', '#', 'R', 'r', '_', '\r', 'G', '0', '9', 'F', 'f', 'E', '\0', '\x80', 'T'};
    const std::size_t at = pick(line.size() + 1);
    const char c = pool[pick(sizeof pool)];
    switch (pick(3)) {
      case 0: if (at < line.size()) line[at] = c; break;
      case 1: line.insert(line.begin() + static_cast<std::ptrdiff_t>(at), c); break;
      default: if (at < line.size()) line.erase(at, 1); break;
    }
  }
  return line;
}

}  // namespace

TEST(CandumpReader, FastPathReadsEveryLineAsTheGrammarDoes) {
  std::mt19937_64 rng(16);
  std::size_t all_frames = 0, all_errors = 0;
  // Files of 2000 lines: mutated names stay below the reader's 255 interfaces.
  for (int file = 0; file < 15; ++file) {
    std::vector<std::string> lines;
    for (int k = 0; k < 2000; ++k) lines.push_back(random_line(rng, k % 3 == 0));
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    const auto path = temp_path("fast_path.log");
    write_text(path, text);

    CandumpReader reader(path, {false, 1000000});
    std::vector<CandumpRecord> got;
    std::vector<std::string> got_names;
    CandumpRecord r;
    while (reader.next(r)) {
      got.push_back(r);
      got_names.emplace_back(r.interface);
    }
    // The expectation: parse_candump_line on each line, as the reader's general path uses it.
    std::size_t g = 0, errors = 0, frames = 0;
    for (std::size_t k = 0; k < lines.size(); ++k) {
      const bool nul = lines[k].find('\0') != std::string::npos;
      const CandumpRecord e = parse_candump_line(lines[k]);
      const LineStatus status = nul ? LineStatus::nul_byte : e.status;
      if (status == LineStatus::blank || status == LineStatus::comment) continue;
      if (status != LineStatus::frame && status != LineStatus::dropcount) {
        ASSERT_LT(errors, reader.errors().size());
        EXPECT_EQ(reader.errors()[errors].line, k + 1) << lines[k];
        EXPECT_EQ(reader.errors()[errors].status, status) << lines[k];
        ++errors;
        continue;
      }
      ASSERT_LT(g, got.size()) << lines[k];
      const CandumpRecord& a = got[g];
      ASSERT_EQ(a.status, e.status) << lines[k];
      EXPECT_EQ(got_names[g], std::string(e.interface)) << lines[k];
      EXPECT_EQ(reader.interfaces()[a.frame.bus], std::string(e.interface)) << lines[k];
      EXPECT_EQ(a.interface_width, e.interface_width) << lines[k];
      EXPECT_EQ(a.direction, e.direction) << lines[k];
      EXPECT_EQ(a.frame.t_ns, e.frame.t_ns) << lines[k];
      EXPECT_EQ(a.frame.id, e.frame.id) << lines[k];
      EXPECT_EQ(a.frame.kind, e.frame.kind) << lines[k];
      EXPECT_EQ(a.frame.extended, e.frame.extended) << lines[k];
      EXPECT_EQ(a.frame.fd, e.frame.fd) << lines[k];
      EXPECT_EQ(a.frame.fd_flags, e.frame.fd_flags) << lines[k];
      EXPECT_EQ(a.frame.length, e.frame.length) << lines[k];
      EXPECT_EQ(a.frame.raw_dlc, e.frame.raw_dlc) << lines[k];
      EXPECT_EQ(a.frame.local, e.frame.local) << lines[k];
      EXPECT_EQ(a.frame.clock, e.frame.clock) << lines[k];
      EXPECT_EQ(a.frame.data, e.frame.data) << lines[k];
      frames += e.status == LineStatus::frame;
      ++g;
    }
    EXPECT_EQ(g, got.size());
    EXPECT_EQ(errors, reader.errors().size());
    EXPECT_EQ(reader.stats().frames, frames);
    EXPECT_EQ(reader.stats().lines, lines.size());
    all_frames += frames;
    all_errors += errors;
  }
  EXPECT_GT(all_frames, 10000u);  // both paths were taken: most lines are valid,
  EXPECT_GT(all_errors, 2000u);   // many mutated ones are not
}

// A frame line after one with a longer payload: bytes beyond the length are zero again.
TEST(CandumpReader, FastPathClearsTheRecordsTail) {
  const auto path = temp_path("tail.log");
  write_text(path, "(1700000000.000000) can0 123##1" + std::string(128, 'A') +
                       "\n(1700000000.000001) can0 123#11\n" + std::string(200, '#') + "\n");
  CandumpReader reader(path);
  CandumpRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.frame.length, 64u);
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.frame.length, 1u);
  std::array<std::uint8_t, 64> want{};
  want[0] = 0x11;
  EXPECT_EQ(r.frame.data, want);
}
