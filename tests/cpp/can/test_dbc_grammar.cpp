// The DBC statement grammar cantools reads, strict and lenient, and the report. Expected
// structures are what cantools 45.1 gives for the same text (checked by hand once with
// cantools.database.load_string, and on real files by tests/python/test_dbc_cantools_differential.py).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tyrefric/can/dbc.hpp"
#include "tyrefric/can/decoder.hpp"

using namespace tyrefric::can;

namespace {

bool report_has(const Database& db, DbcNote::Kind kind, const std::string& part) {
  for (const auto& n : db.report) {
    if (n.kind == kind && n.text.find(part) != std::string::npos) return true;
  }
  return false;
}

std::string error_of(const std::string& text, bool strict = true) {
  try {
    parse_dbc(text, "t.dbc", {strict});
  } catch (const DbcError& e) {
    return e.what();
  }
  return "no error";
}

Frame frame(std::uint32_t id, std::initializer_list<int> bytes, bool extended = false) {
  Frame f;
  f.id = id, f.extended = extended, f.length = static_cast<std::uint8_t>(bytes.size());
  int i = 0;
  for (int b : bytes) f.data[static_cast<std::size_t>(i++)] = static_cast<std::uint8_t>(b);
  return f;
}

}  // namespace

TEST(DbcGrammar, NodeListOverSeveralLinesKeepsTheMessages) {
  // tesla_powertrain.dbc: a BU_ list on several lines used to hide every message.
  const auto db = parse_dbc("VERSION \"\"\nNS_ :\n\tCM_\n\tBA_\n\nBS_:\nBU_: A\n  B\n  C\n"
                            "BO_ 1 M1: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" B\nBO_ 2 M2: 8 B\n");
  ASSERT_EQ(db.messages.size(), 2u);
  EXPECT_EQ(db.messages[1].name, "M2");
}

TEST(DbcGrammar, CommentWithoutSemicolonStrictFailsLenientKeepsWhatFollows) {
  const std::string text = "BO_ 1 M1: 8 A\nCM_ BO_ 1 \"no semicolon\"\nBO_ 2 M2: 8 A\nBO_ 3 M3: 8 A\n";
  EXPECT_EQ(error_of(text), "t.dbc:3: CM_ (line 2): expected ';' before 'BO_'");
  const auto db = parse_dbc(text, "t.dbc", {false});
  ASSERT_EQ(db.messages.size(), 3u);
  EXPECT_TRUE(report_has(db, DbcNote::Kind::lenient, "CM_ has no ';'"));
}

TEST(DbcGrammar, IndependentSignalsPseudoMessageIsSkippedBeforeTheIdCheck) {
  const auto db = parse_dbc("BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n"
                            " SG_ Orphan : 0|8@1+ (1,0) [0|0] \"\" X\nBO_ 5 Real: 1 X\n");
  ASSERT_EQ(db.messages.size(), 1u);
  EXPECT_TRUE(report_has(db, DbcNote::Kind::skipped, "VECTOR__INDEPENDENT_SIG_MSG: 1 signals"));
}

TEST(DbcGrammar, ExtendedAndCascadedMultiplexing) {
  // cantools tests/files/dbc/issue_184_extended_mux_cascaded.dbc, shortened: MUX_A selects
  // muxed_A_1 (1) and muxed_A_2_MUX_B (2), which selects muxed_B_0 (0) and muxed_B_1 (1).
  const std::string text =
      "BO_ 2147483649 ext_MUX_cascaded: 8 X\n"
      " SG_ muxed_B_1 m1 : 24|8@1- (1,0) [0|0] \"\" X\n"
      " SG_ muxed_B_0 m0 : 16|8@1- (1,0) [0|0] \"\" X\n"
      " SG_ muxed_A_2_MUX_B m2M : 8|8@1- (1,0) [0|0] \"\" X\n"
      " SG_ muxed_A_1 m1 : 8|8@1- (1,0) [0|0] \"\" X\n"
      " SG_ MUX_A M : 0|8@1- (1,0) [0|0] \"\" X\n"
      "SG_MUL_VAL_ 2147483649 muxed_B_1 muxed_A_2_MUX_B 1-1;\n"
      "SG_MUL_VAL_ 2147483649 muxed_B_0 muxed_A_2_MUX_B 0-0;\n"
      "SG_MUL_VAL_ 2147483649 muxed_A_2_MUX_B MUX_A 2-2;\n"
      "SG_MUL_VAL_ 2147483649 muxed_A_1 MUX_A 1-1;\n";
  const auto db = parse_dbc(text);
  const Message& m = db.messages.at(0);
  EXPECT_EQ(m.signals[0].multiplexer, 2);  // muxed_B_1 under muxed_A_2_MUX_B
  EXPECT_EQ(m.signals[2].multiplexer, 4);  // muxed_A_2_MUX_B under MUX_A
  EXPECT_TRUE(m.signals[2].is_multiplexer);
  const Decoder d(db);
  double v[5];
  std::uint8_t p[5];
  // MUX_A = 2 -> muxed_A_2_MUX_B = 1 -> muxed_B_1 = byte 3 (signed: 0xFE = -2).
  auto r = d.decode(frame(1, {2, 1, 0x11, 0xFE, 0, 0, 0, 0}, true), v, p);
  EXPECT_EQ(r.status, DecodeStatus::ok);
  EXPECT_EQ((std::array<int, 5>{p[0], p[1], p[2], p[3], p[4]}), (std::array<int, 5>{1, 0, 1, 0, 1}));
  EXPECT_EQ(v[0], -2.0);
  // MUX_A = 1 -> muxed_A_1 only (byte 1 read as muxed_A_1, not as the inner multiplexer).
  r = d.decode(frame(1, {1, 7, 0, 0, 0, 0, 0, 0}, true), v, p);
  EXPECT_EQ((std::array<int, 5>{p[0], p[1], p[2], p[3], p[4]}), (std::array<int, 5>{0, 0, 0, 1, 1}));
  EXPECT_EQ(v[3], 7.0);
  // MUX_A = 2 but the inner multiplexer selects nothing with 5: flagged (cantools refuses).
  r = d.decode(frame(1, {2, 5, 0, 0, 0, 0, 0, 0}, true), v, p);
  EXPECT_EQ(r.status, DecodeStatus::unknown_multiplexer);
}

TEST(DbcGrammar, MuxValueRangesSelectEveryValueInThem) {
  const auto db = parse_dbc("BO_ 10 R: 2 X\n SG_ Mux M : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ A m0 : 8|8@1+ (1,0) [0|0] \"\" X\n"
                            "SG_MUL_VAL_ 10 A Mux 3-5, 9-9;\n");
  const Signal& a = db.messages[0].signals[1];
  ASSERT_EQ(a.multiplexer_ids.size(), 3u);  // {0} from m0, 3-5, 9
  EXPECT_TRUE(a.selected_by(0) && a.selected_by(4) && a.selected_by(9));
  EXPECT_FALSE(a.selected_by(6));
}

TEST(DbcGrammar, MultiplexedWithoutMultiplexerIsPlainAsInCantools) {
  // vw_pq.dbc Motor_2: "MO2_Mp_Code m" and m0..m3 signals but no M.
  const auto db = parse_dbc("BO_ 648 Motor_2: 8 X\n SG_ Code m : 6|2@1+ (1,0) [0|3] \"\" X\n"
                            " SG_ Low m2 : 0|6@1+ (1,0) [0|63] \"\" X\n");
  EXPECT_EQ(db.messages[0].signals[1].multiplexer, -1);
  EXPECT_TRUE(report_has(db, DbcNote::Kind::changed, "without a multiplexer M"));
}

TEST(DbcGrammar, FrameFormatAndLongNamesFromAttributes) {
  const std::string text =
      "BO_ 100 Short: 64 X\n SG_ Sig : 0|8@1+ (1,0) [0|0] \"\" X\nBO_ 101 Classic: 8 X\n"
      "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n"
      "BA_DEF_ BO_ \"SystemMessageLongSymbol\" STRING ;\nBA_DEF_ SG_ \"SystemSignalLongSymbol\" STRING ;\n"
      "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n"
      "BA_ \"VFrameFormat\" BO_ 100 2;\n"
      "BA_ \"SystemMessageLongSymbol\" BO_ 100 \"A_Much_Longer_Message_Name_Than_32_Chars\";\n"
      "BA_ \"SystemSignalLongSymbol\" SG_ 100 Sig \"A_Much_Longer_Signal_Name_Than_32_Chars\";\n";
  const auto db = parse_dbc(text);
  ASSERT_NE(db.find("A_Much_Longer_Message_Name_Than_32_Chars"), nullptr);
  const Message& fd = *db.find(100, false);
  EXPECT_TRUE(fd.fd);
  EXPECT_FALSE(db.find(101, false)->fd);
  EXPECT_NE(fd.find_signal("A_Much_Longer_Signal_Name_Than_32_Chars"), nullptr);
}

TEST(DbcGrammar, Cp1252TextBecomesUtf8AndUtf8StaysAsIs) {
  const auto cp = parse_dbc(std::string("BO_ 1 M: 1 X\n SG_ T : 0|8@1+ (1,0) [0|0] \"\xB0" "C\" X\n"));
  EXPECT_EQ(cp.messages[0].signals[0].unit, "\xC2\xB0" "C");
  const auto utf = parse_dbc(std::string("BO_ 1 M: 1 X\n SG_ T : 0|8@1+ (1,0) [0|0] \"\xC2\xB0" "C\" X\n"));
  EXPECT_EQ(utf.messages[0].signals[0].unit, "\xC2\xB0" "C");
  EXPECT_EQ(dbc_text_to_utf8("\x80"), "\xE2\x82\xAC");  // cp1252 0x80 = euro sign
}

TEST(DbcGrammar, OverrunningSignalStrictErrorLenientKeptAndDecodedFromLongFrames) {
  const std::string text = "BO_ 976 Lenkhilfe_1: 2 X\n SG_ In : 0|8@1+ (1,0) [0|0] \"\" X\n"
                           " SG_ Beyond : 32|8@1+ (1,0) [0|0] \"\" X\n";
  EXPECT_EQ(error_of(text), "t.dbc:3: signal 'Beyond' (start 32, size 8) does not fit message 'Lenkhilfe_1' of 2 bytes");
  const auto db = parse_dbc(text, "t.dbc", {false});
  ASSERT_EQ(db.messages[0].signals.size(), 2u);
  EXPECT_TRUE(db.messages[0].signals[1].overruns_message);
  EXPECT_TRUE(report_has(db, DbcNote::Kind::lenient, "does not fit"));
  const Decoder d(db);
  double v[2];
  std::uint8_t p[2];
  auto r = d.decode(frame(976, {7, 0}), v, p);
  EXPECT_EQ(r.status, DecodeStatus::signal_beyond_frame);
  EXPECT_EQ(p[0], 1);
  EXPECT_EQ(p[1], 0);
  r = d.decode(frame(976, {7, 0, 0, 0, 9, 0, 0, 0}), v, p);
  EXPECT_EQ(r.status, DecodeStatus::longer_than_defined);
  EXPECT_EQ(v[1], 9.0);
}

TEST(DbcGrammar, LenientModeNamesEveryDroppedSignalAndMessage) {
  const std::string text = "BO_ 1 M: 8 X\n SG_ Bad : 0|8@1+ (x,0) [0|0] \"\" X\n SG_ Good : 8|8@1+ (1,0) [0|0] \"\" X\n"
                           "BO_ 4000 TooBig: 8 X\nBO_ 2 N: 8 X\n";
  const auto db = parse_dbc(text, "t.dbc", {false});
  ASSERT_EQ(db.messages.size(), 2u);
  EXPECT_EQ(db.messages[0].signals.size(), 1u);
  EXPECT_TRUE(report_has(db, DbcNote::Kind::dropped, "signal 'Bad' of message 'M' not read"));
  EXPECT_TRUE(report_has(db, DbcNote::Kind::dropped, "message 'TooBig': id 4000 is out of range"));
}

TEST(DbcGrammar, UnknownStatementsAreCountedInTheReport) {
  const auto db = parse_dbc("BO_ 1 M: 8 X\nCM_ \"a\";\nCM_ BO_ 1 \"b\";\nBA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 100;\n"
                            "BA_ \"GenMsgCycleTime\" BO_ 1 10;\nCAT_DEF_ 1 x 2;\n");
  EXPECT_TRUE(report_has(db, DbcNote::Kind::skipped, "2 CM_ statements"));
  EXPECT_TRUE(report_has(db, DbcNote::Kind::skipped, "1 CAT_DEF_ statement"));
  EXPECT_TRUE(report_has(db, DbcNote::Kind::skipped, "1 BA_ (attributes"));
}

TEST(DbcGrammar, LoadingADirectoryIsAnError) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    load_dbc(dir);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "DBC '" + dir + "': is a directory, expected a DBC file");
  }
}
