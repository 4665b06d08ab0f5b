// DBC parsing and decoding against values computed by hand in each test.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "can/detail/bit_layout.hpp"

#include "tyrefric/can/dbc.hpp"
#include "tyrefric/can/decoder.hpp"

using namespace tyrefric::can;

namespace {

const char* const kEdgeDbc = R"(VERSION "edge cases"

NS_ :
	NS_DESC_
	CM_
	BA_DEF_
	VAL_TABLE_

BS_:

BU_: ECU TESTER

VAL_TABLE_ Gears 0 "P" 1 "R" ;

BO_ 256 Moto: 8 ECU
 SG_ Twelve : 7|12@0+ (1,0) [0|4095] "" TESTER
 SG_ Thirteen : 26|13@0+ (1,0) [0|8191] "rpm" TESTER,ECU

BO_ 257 Big: 8 ECU
 SG_ U64 : 0|64@1+ (1,0) [0|0] ""  TESTER

BO_ 258 BigSigned: 8 ECU
 SG_ S64 : 0|64@1- (1,0) [0|0] "" TESTER

BO_ 259 BigMoto: 8 ECU
 SG_ M64 : 7|64@0+ (1,0) [0|0] "" TESTER

BO_ 260 Scaled: 3 ECU
 SG_ Neg : 0|8@1- (-0.5,10) [-53.5|74] "N" TESTER
 SG_ Cross : 12|12@1+ (0.25,-100) [-100|923.75] "km/h" TESTER

BO_ 2147484160 Muxed: 3 ECU
 SG_ Mux M : 0|8@1+ (1,0) [0|255] "" TESTER
 SG_ A m0 : 8|16@1+ (0.1,0) [0|6553.5] "V" TESTER
 SG_ B m1 : 8|16@1- (1,-5) [-32773|32762] "" TESTER
 SG_ Always : 23|1@0+ (1,0) [0|1] "" TESTER

BO_ 261 Floats: 8 ECU
 SG_ F32 : 0|32@1- (1,0) [0|0] "" TESTER
 SG_ F32Moto : 39|32@0- (2,1) [0|0] "" TESTER

CM_ "database comment; with a semicolon
spanning lines";
CM_ SG_ 256 Twelve "comment for Twelve";
BA_DEF_ BO_ "GenMsgCycleTime" INT 0 10000;
BA_DEF_DEF_ "GenMsgCycleTime" 100;
BA_ "GenMsgCycleTime" BO_ 256 10;
VAL_ 2147484160 Mux 0 "volts" 1 "offset" ;
SIG_VALTYPE_ 261 F32 : 1;
SIG_VALTYPE_ 261 F32Moto : 1;
)";

// The fixture's "Always" shares bit 23 with A and B: cantools strict=True rejects that, so
// the decoding tests read it leniently (as the cantools parity test does).
constexpr DbcOptions kLenient{false};

Frame frame_of(std::uint32_t id, std::initializer_list<int> bytes, bool extended = false) {
  Frame f;
  f.id = id;
  f.extended = extended;
  f.length = static_cast<std::uint8_t>(bytes.size());
  int i = 0;
  for (int b : bytes) f.data[i++] = static_cast<std::uint8_t>(b);
  return f;
}

struct Decoded {
  DecodeResult result;
  double values[8] = {};
  std::uint8_t present[8] = {};
};

Decoded run(const Decoder& d, const Frame& f) {
  Decoded out;
  out.result = d.decode(f, out.values, out.present);
  return out;
}

}  // namespace

TEST(Dbc, ParsesMessagesSignalsAndSkipsTheRest) {
  const auto db = parse_dbc(kEdgeDbc, "edge.dbc", kLenient);
  ASSERT_EQ(db.messages.size(), 7u);
  const Message* muxed = db.find("Muxed");
  ASSERT_NE(muxed, nullptr);
  EXPECT_TRUE(muxed->extended);
  EXPECT_EQ(muxed->id, 512u);  // 2147484160 = 0x80000000 | 0x200
  EXPECT_EQ(muxed->multiplexer, 0);
  const Signal* b = muxed->find_signal("B");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->multiplexer, 0);
  ASSERT_EQ(b->multiplexer_ids.size(), 1u);
  EXPECT_EQ(b->multiplexer_ids[0].first, 1);
  EXPECT_EQ(b->type, ValueType::signed_integer);
  const Signal* mux = muxed->find_signal("Mux");
  ASSERT_EQ(mux->value_descriptions.size(), 2u);
  EXPECT_EQ(mux->value_descriptions[1].text, "offset");
  const Signal* thirteen = db.find(256, false)->find_signal("Thirteen");
  EXPECT_EQ(thirteen->byte_order, ByteOrder::big_endian);
  EXPECT_EQ(thirteen->unit, "rpm");
  ASSERT_EQ(thirteen->receivers.size(), 2u);
  EXPECT_EQ(thirteen->receivers[1], "ECU");
  const Signal* cross = db.find("Scaled")->find_signal("Cross");
  EXPECT_DOUBLE_EQ(cross->factor, 0.25);
  EXPECT_DOUBLE_EQ(cross->offset, -100.0);
  EXPECT_DOUBLE_EQ(cross->maximum, 923.75);
  EXPECT_EQ(db.find("Floats")->find_signal("F32")->type, ValueType::float32);
}

TEST(Decoder, MotorolaSignalsCrossingBytes) {
  const Decoder d(parse_dbc(kEdgeDbc, "<dbc>", kLenient));
  // Twelve: MSB at byte0 bit7 -> byte0 (8 bits) then byte1 bits 7..4: 0xAB, 0xC -> 0xABC.
  // Thirteen: MSB at bit 26 = byte3 bit2 -> byte3 bits 2..0 (3), byte4 (8), byte5 bits 7..6 (2):
  //   0b101, 0xFF, 0b10 -> 5*1024 + 255*4 + 2 = 6142.
  const auto r = run(d, frame_of(256, {0xAB, 0xC7, 0x00, 0x05, 0xFF, 0x80, 0x00, 0x00}));
  ASSERT_EQ(r.result.status, DecodeStatus::ok);
  EXPECT_EQ(r.values[0], 2748.0);
  EXPECT_EQ(r.values[1], 6142.0);
}

TEST(Decoder, SixtyFourBitSignals) {
  const Decoder d(parse_dbc(kEdgeDbc, "<dbc>", kLenient));
  const auto f = [](std::uint32_t id) { return frame_of(id, {0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x88}); };
  // Intel: bytes little-endian -> 0x8807060504030201.
  EXPECT_EQ(run(d, f(257)).values[0], static_cast<double>(0x8807060504030201ull));
  // Signed: the same bits as two's complement = 0x8807060504030201 - 2^64.
  EXPECT_EQ(run(d, f(258)).values[0], -static_cast<double>(0x77F8F9FAFBFCFDFFull));
  // Motorola from bit 7: bytes big-endian -> 0x0102030405060788.
  EXPECT_EQ(run(d, f(259)).values[0], static_cast<double>(0x0102030405060788ull));
}

TEST(Decoder, NegativeFactorAndOffset) {
  const Decoder d(parse_dbc(kEdgeDbc, "<dbc>", kLenient));
  // Neg: raw 0xFE = -2 -> -2 * -0.5 + 10 = 11.
  // Cross: Intel bits 12..23 = byte1 high nibble (low 4 bits of raw) + byte2 (high 8):
  //   byte1 = 0x70, byte2 = 0x12 -> raw 0x127 = 295 -> 295 * 0.25 - 100 = -26.25.
  const auto r = run(d, frame_of(260, {0xFE, 0x70, 0x12}));
  ASSERT_EQ(r.result.status, DecodeStatus::ok);
  EXPECT_EQ(r.values[0], 11.0);
  EXPECT_EQ(r.values[1], -26.25);
}

TEST(Decoder, Multiplexer) {
  const Decoder d(parse_dbc(kEdgeDbc, "<dbc>", kLenient));
  // Mux = 1 selects B: raw 0xFFFF = -1 -> -1 - 5 = -6; A absent; Always = byte2 bit7.
  auto r = run(d, frame_of(512, {0x01, 0xFF, 0xFF}, true));
  ASSERT_EQ(r.result.status, DecodeStatus::ok);
  EXPECT_EQ(r.present[0], 1);
  EXPECT_EQ(r.values[0], 1.0);
  EXPECT_EQ(r.present[1], 0);
  EXPECT_EQ(r.present[2], 1);
  EXPECT_EQ(r.values[2], -6.0);
  EXPECT_EQ(r.values[3], 1.0);
  // Mux = 0 selects A: 0x0102 little-endian = 513 * 0.1... bytes 0x02, 0x01 -> 258 -> 25.8 V.
  r = run(d, frame_of(512, {0x00, 0x02, 0x01}, true));
  EXPECT_EQ(r.present[1], 1);
  EXPECT_NEAR(r.values[1], 25.8, 1e-12);
  EXPECT_EQ(r.present[2], 0);
  // Mux = 7 selects nobody.
  r = run(d, frame_of(512, {0x07, 0x00, 0x00}, true));
  EXPECT_EQ(r.result.status, DecodeStatus::unknown_multiplexer);
  EXPECT_EQ(r.present[1] + r.present[2], 0);
  // The same id as an 11-bit frame is a different message.
  EXPECT_EQ(run(d, frame_of(512, {0, 0, 0})).result.status, DecodeStatus::unknown_id);
}

TEST(Decoder, FloatSignals) {
  const Decoder d(parse_dbc(kEdgeDbc, "<dbc>", kLenient));
  // F32 Intel: 1.5f = 0x3FC00000 -> bytes 00 00 C0 3F. F32Moto from bit 39 (byte4 MSB):
  // -2.0f = 0xC0000000 big-endian, then *2 + 1 = -3.
  const auto r = run(d, frame_of(261, {0x00, 0x00, 0xC0, 0x3F, 0xC0, 0x00, 0x00, 0x00}));
  EXPECT_EQ(r.values[0], 1.5);
  EXPECT_EQ(r.values[1], -3.0);
}

TEST(Decoder, LengthAndKindChecks) {
  const Decoder d(parse_dbc(kEdgeDbc, "<dbc>", kLenient));
  EXPECT_EQ(run(d, frame_of(260, {0xFE, 0x70})).result.status, DecodeStatus::too_short);
  EXPECT_EQ(run(d, frame_of(260, {0xFE, 0x70, 0x12, 0x00})).result.status, DecodeStatus::longer_than_defined);
  Frame rtr = frame_of(260, {});
  rtr.kind = FrameKind::remote;
  EXPECT_EQ(run(d, rtr).result.status, DecodeStatus::not_data_frame);
  EXPECT_EQ(run(d, frame_of(0x7FF, {})).result.status, DecodeStatus::unknown_id);
}

TEST(Decoder, EncodeInvertsDecode) {
  const Decoder d(parse_dbc(kEdgeDbc, "<dbc>", kLenient));
  const int scaled = d.find(260, false);
  const double values[2] = {11.0, -26.25};
  Frame f;
  ASSERT_TRUE(d.encode(scaled, values, f));
  EXPECT_EQ(f.length, 3);
  EXPECT_EQ(f.data[0], 0xFE);
  EXPECT_EQ(f.data[1], 0x70);
  EXPECT_EQ(f.data[2], 0x12);
  // Saturates at the raw range: Neg raw -128 -> 74 N is the top.
  const double big[2] = {1e9, -1e9};
  ASSERT_TRUE(d.encode(scaled, big, f));
  EXPECT_EQ(f.data[0], 0x80);
  EXPECT_EQ(run(d, f).values[1], -100.0);
}

TEST(Dbc, ErrorsNameLineAndProblem) {
  auto message_of = [](const char* text) {
    try {
      parse_dbc(text, "bad.dbc");
    } catch (const DbcError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message_of("BO_ 1 M: 2 X\n SG_ S : 10|8@1+ (1,0) [0|0] \"\" X\n"),
            "bad.dbc:2: signal 'S' (start 10, size 8) does not fit message 'M' of 2 bytes");
  EXPECT_EQ(message_of("BO_ 1 M: 8 X\n SG_ S : 0|8@2+ (1,0) [0|0] \"\" X\n"),
            "bad.dbc:2: signal 'S': byte order must be 0 (Motorola) or 1 (Intel), got 2");
  EXPECT_EQ(message_of("BO_ 1 M: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ S : 8|8@1+ (1,0) [0|0] \"\" X\n"),
            "bad.dbc:3: message 'M': duplicate signal 'S'");
  // mN without an M is read as a plain signal (cantools), with a note.
  EXPECT_EQ(message_of("BO_ 1 M: 8 X\n SG_ S m1 : 0|8@1+ (1,0) [0|0] \"\" X\n"), "no error");
  EXPECT_EQ(message_of("BO_ 2048 M: 8 X\n"), "bad.dbc:1: message 'M': id 2048 is out of range for a 11-bit id");
  EXPECT_EQ(message_of("BO_ 1 M: 8 X\nBO_ 1 N: 8 X\n"), "bad.dbc:2: duplicate message id 1");
  EXPECT_EQ(message_of("BO_ 1 M: 8 X\n SG_ S : 0|8@1+ (x,0) [0|0] \"\" X\n"),
            "bad.dbc:2: expected factor (a number), got 'x'");
  EXPECT_EQ(message_of(kEdgeDbc), "bad.dbc:32: message 'Muxed': signals 'Always' and 'B' overlap");
  EXPECT_EQ(message_of(" SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n"), "bad.dbc:1: SG_ outside a message (no BO_ before it)");
  EXPECT_EQ(message_of("CM_ \"open"), "bad.dbc:1: unterminated string");
}

TEST(Dbc, BundledFilesLoad) {
  for (const char* name : {"vehicle_esc.dbc", "correvit_s350.dbc", "bk5150_canopen.dbc", "arm_angle_adc.dbc",
                           "estimator_output.dbc"}) {
    const auto db = load_dbc(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc/" + name);
    EXPECT_GE(db.messages.size(), 1u) << name;
    EXPECT_NO_THROW(Decoder{db}) << name;
  }
}

// The word path (one shift and mask of the little- or big-endian word) gives the raw value
// the byte segments give, for every field that fits in 8 bytes, and every such field has one.
TEST(BitLayout, WordPathEqualsByteSegments) {
  std::mt19937_64 rng(8);
  for (int order = 0; order < 2; ++order) {
    const ByteOrder bo = order ? ByteOrder::big_endian : ByteOrder::little_endian;
    for (unsigned start = 0; start < 64; ++start) {
      for (unsigned size = 1; size <= 64; ++size) {
        tyrefric::can::detail::BitLayout layout;
        tyrefric::can::detail::WordLayout word;
        const bool fits = tyrefric::can::detail::make_layout(start, size, bo, 8, layout);
        ASSERT_EQ(tyrefric::can::detail::make_word_layout(start, size, bo, word), fits) << start << " " << size;
        if (!fits) continue;
        for (int trial = 0; trial < 4; ++trial) {
          std::array<std::uint8_t, 64> data{};
          for (int b = 0; b < 8; ++b) data[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(rng());
          const std::uint64_t le = tyrefric::can::detail::load_le_word(data.data());
          const std::uint64_t be = tyrefric::can::detail::load_be_word(data.data());
          ASSERT_EQ(tyrefric::can::detail::extract_word(word, le, be), tyrefric::can::detail::extract(layout, data.data()))
              << (order ? "Motorola" : "Intel") << " start " << start << " size " << size;
        }
      }
    }
  }
}
