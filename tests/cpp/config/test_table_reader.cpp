// The shared TOML reader: every error names the key path, the value and the expectation.
#include "config/table_reader.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>

using tyrefric::ConfigError;
using tyrefric::config::parse_string;
using tyrefric::config::TableReader;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

const char* kDoc = R"(
top = 1
[suspension.left]
lower_ball_joint_m = [0.01, 0.745]
upper_strut_mount_m = [-0.075, 0.6, 0.78]
ratio = -2
name = "x"
mode = "tabel"
table = [1.0, 2.0, 2.0]
grid = [[1, 2], [3]]
flag = 3
)";

}  // namespace

TEST(TableReader, ErrorsNameKeyPathValueAndExpectation) {
  const auto doc = parse_string(kDoc, "test.toml");
  TableReader root(doc, "");
  auto left = root.table("suspension").table("left");
  EXPECT_EQ(error_of([&] { left.vec3("lower_ball_joint_m"); }),
            "suspension.left.lower_ball_joint_m: expected 3 numbers, got 2");
  EXPECT_EQ(left.vec3("upper_strut_mount_m"), Eigen::Vector3d(-0.075, 0.6, 0.78));
  EXPECT_EQ(error_of([&] { left.positive("ratio"); }), "suspension.left.ratio: expected a number > 0, got -2");
  EXPECT_EQ(error_of([&] { left.number("name"); }), "suspension.left.name: expected a number, got \"x\"");
  EXPECT_EQ(error_of([&] { left.choice("mode", {"table", "power_law"}); }),
            "suspension.left.mode: expected one of \"table\", \"power_law\", got \"tabel\"");
  EXPECT_EQ(error_of([&] { left.strictly_increasing("table"); }),
            "suspension.left.table: expected strictly increasing values, but element 2 (2) is not greater "
            "than element 1 (2)");
  EXPECT_EQ(error_of([&] { left.matrix("grid"); }), "suspension.left.grid[1]: expected 2 numbers, got 1");
  EXPECT_EQ(error_of([&] { left.boolean_or("flag", false); }), "suspension.left.flag: expected true or false, got 3");
  EXPECT_EQ(error_of([&] { left.number("missing_m"); }), "suspension.left.missing_m: required key is missing");
  EXPECT_DOUBLE_EQ(left.number_or("absent", 4.5), 4.5);
}

TEST(TableReader, UnknownKeysAreErrors) {
  const auto doc = parse_string("a = 1\nb = 2\n", "t.toml");
  TableReader root(doc, "");
  EXPECT_DOUBLE_EQ(root.number("a"), 1.0);
  EXPECT_EQ(error_of([&] { root.finish(); }), "b: unknown key");
  root.skip("b");
  EXPECT_NO_THROW(root.finish());
}

TEST(TableReader, SyntaxErrorsNameSourceAndLine) {
  const std::string message = error_of([] { parse_string("a = 1\nb = [1, \n", "broken.toml"); });
  EXPECT_NE(message.find("cannot parse broken.toml:"), std::string::npos) << message;
  EXPECT_NE(message.find("broken.toml:2:"), std::string::npos) << message;  // line of the open array
}

TEST(TableReader, ArraysOfTablesNameEachElementByIndex) {
  const auto doc = parse_string(R"(
[[curve]]
fz_n = 4000.0
[[curve]]
fz_n = -1.0
extra = 2
[other]
inline = [{fz_n = 1.0}, 3]
empty = []
scalar = 5
)", "t.toml");
  TableReader root(doc, "");
  auto curves = root.tables("curve");
  ASSERT_EQ(curves.size(), 2u);
  EXPECT_EQ(curves[0].prefix(), "curve[0]");
  EXPECT_DOUBLE_EQ(curves[0].positive("fz_n"), 4000.0);
  EXPECT_NO_THROW(curves[0].finish());
  EXPECT_EQ(error_of([&] { curves[1].positive("fz_n"); }), "curve[1].fz_n: expected a number > 0, got -1");
  EXPECT_EQ(error_of([&] { curves[1].finish(); }), "curve[1].extra: unknown key");
  EXPECT_EQ(error_of([&] { root.tables("curve", 3); }), "curve: expected at least 3 tables, got 2");
  auto other = root.table("other");
  EXPECT_EQ(error_of([&] { other.tables("inline"); }), "other.inline[1]: expected a table, got 3");
  EXPECT_EQ(error_of([&] { other.tables("empty"); }), "other.empty: expected at least 1 table, got 0");
  EXPECT_EQ(error_of([&] { other.tables("scalar"); }), "other.scalar: expected an array of tables, got 5");
  EXPECT_EQ(error_of([&] { other.tables("missing"); }), "other.missing: required key is missing");
}

TEST(TableReader, OptionalIntegersRefuseFractionsAndRangesNameTheValue) {
  const auto doc = parse_string("count = 10\nhalf = 2.5\nwhole = 2.0\nbig = 7\n", "test.toml");
  TableReader t(doc, "fusion");
  EXPECT_EQ(t.integer_in_or("count", 0, 100, 3), 10);
  EXPECT_EQ(t.integer_in_or("absent", 0, 100, 3), 3);
  EXPECT_EQ(error_of([&] { t.integer_in_or("half", 0, 100, 3); }), "fusion.half: expected an integer, got 2.5");
  EXPECT_EQ(error_of([&] { t.integer_in_or("whole", 0, 100, 3); }), "fusion.whole: expected an integer, got 2.0");
  EXPECT_EQ(error_of([&] { t.integer_in_or("big", 0, 5, 3); }), "fusion.big: expected an integer in [0, 5], got 7");
}
