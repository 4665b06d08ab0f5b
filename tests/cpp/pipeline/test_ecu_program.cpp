// tyrefric-ecu as a program: --replay of a hand-made log gives the CSV (columns, 200 Hz grid,
// values by hand), the summary and the output frames; --can reports the missing PF_CAN
// (EAFNOSUPPORT) of this machine clearly; bad arguments are named with their value.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "handmade_log.hpp"
#include "tyrefric/pipeline/estimate_output.hpp"

namespace {

namespace hml = tyrefric::testing;
const std::string kConfig = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml";

struct Result {
  int status = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string tmp(const std::string& name) {
  return "/tmp/tyrefric_ecu_test_" + std::to_string(::getpid()) + "_" + name;
}

Result ecu(const std::string& args) {
  const std::string out = tmp("stdout"), err = tmp("stderr");
  const std::string cmd = std::string(TYREFRIC_ECU_EXECUTABLE) + " " + args + " >" + out + " 2>" + err;
  const int rc = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) v.push_back(item);
  return v;
}

}  // namespace

TEST(EcuProgram, ReplayWritesTheCsvSummaryAndOutputFrames) {
  hml::LogPlan plan;
  plan.duration_s = 0.5;
  const auto lines = hml::handmade_lines(plan);
  std::size_t per_if[3] = {0, 0, 0};
  for (const auto& l : lines) ++per_if[l.text[3] - '0'];
  const std::string log = tmp("in.log"), csv = tmp("out.csv"), tx = tmp("tx.log");
  hml::write_log(log, lines);
  const Result r = ecu("--config " + kConfig + " --replay " + log + " --output " + csv + " --tx-log " + tx);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  const std::vector<std::string> rows = split(slurp(csv), '\n');
  ASSERT_EQ(rows.size(), 101u);  // header + 100 ticks of 5 ms
  const std::vector<std::string> header = split(rows[0], ',');
  ASSERT_EQ(header.size(), tyrefric::estimator::kOutputColumnCount);
  for (std::size_t i = 0; i < header.size(); ++i) EXPECT_EQ(header[i], tyrefric::estimator::kOutputColumns[i].name);
  std::size_t col_vx = 0, col_vy = 0, col_vflags = 0;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "vx") col_vx = i;
    if (header[i] == "vy") col_vy = i;
    if (header[i] == "vehicle_flags") col_vflags = i;
  }
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto cells = split(rows[k], ',');
    ASSERT_EQ(cells.size(), header.size()) << k;
    EXPECT_NEAR(std::stod(cells[0]), 1700000000.0 + 0.005 * static_cast<double>(k - 1), 1e-6) << k;
    for (const auto& c : cells) ASSERT_EQ(c.find("nan"), std::string::npos) << rows[k];
  }
  // CG velocity from the optical sensor at y_s = -0.85 m (docs/method.md 2): vx = vx_s + r y_s,
  // vy = vy_s - r x_s with vx_s = 20 m/s, vy_s = -1 m/s, r = 10 deg/s, x_s = 0.
  const auto mid = split(rows[60], ',');
  const double r_yaw = 10.0 * hml::kPi / 180.0;
  EXPECT_NEAR(std::stod(mid[col_vx]), 20.0 + r_yaw * -0.85, 1e-9);
  EXPECT_NEAR(std::stod(mid[col_vy]), -1.0, 1e-9);
  EXPECT_EQ(std::stoul(mid[col_vflags]) & (1u << 5), 0u) << "stale_input with every input fresh";
  EXPECT_NE(std::stoul(split(rows[1], ',')[col_vflags]) & (1u << 5), 0u) << "first tick: nothing received yet";
  // Summary: frames per bus (sorted names: optical = can1, tie_rod = can2, vehicle = can0).
  const std::string frames = "frames: " + std::to_string(lines.size()) + ", optical " + std::to_string(per_if[1]) +
                             ", tie_rod " + std::to_string(per_if[2]) + ", vehicle " + std::to_string(per_if[0]);
  EXPECT_NE(r.err.find(frames), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("decode errors: 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bus-state changes:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stale periods: 1"), std::string::npos) << r.err;
  // Output frames at 50 Hz: 25 cycles x (Estimate_FL, Estimate_FR).
  const auto tx_lines = split(slurp(tx), '\n');
  ASSERT_EQ(tx_lines.size(), 50u);
  EXPECT_NE(tx_lines[0].find(" tx 3A0#"), std::string::npos) << tx_lines[0];
  EXPECT_NE(tx_lines[1].find(" tx 3A1#"), std::string::npos) << tx_lines[1];
  for (const auto& p : {log, csv, tx}) std::remove(p.c_str());
}

TEST(EcuProgram, LiveCanWithoutPfCanSaysSo) {
  if (::access("/proc/net/can", F_OK) == 0) GTEST_SKIP() << "this kernel has PF_CAN; the EAFNOSUPPORT path cannot be shown";
  const Result r = ecu("--config " + kConfig + " --can vehicle=can0,optical=can1,tie_rod=can2");
  EXPECT_EQ(r.status, 3);
  EXPECT_TRUE(r.out.empty()) << "no CSV header before the inputs are open";
  EXPECT_NE(r.err.find("no PF_CAN socket support"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("EAFNOSUPPORT"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--replay LOG"), std::string::npos) << r.err;
  // Sending the estimates needs PF_CAN too: refused before any output.
  const std::string log = tmp("tx_in.log");
  hml::write_log(log, hml::handmade_lines({}));
  const Result t = ecu("--config " + kConfig + " --replay " + log + " --tx can9");
  std::remove(log.c_str());
  EXPECT_EQ(t.status, 3);
  EXPECT_TRUE(t.out.empty());
  EXPECT_NE(t.err.find("CAN interface 'can9' (--tx): this kernel has no PF_CAN socket support"), std::string::npos) << t.err;
}

TEST(EcuProgram, BadArgumentsAreNamedWithTheirValue) {
  Result r = ecu("--config " + kConfig + " --can vehicle");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--can 'vehicle': expected NAME=VALUE items separated by commas, got 'vehicle'"), std::string::npos) << r.err;
  r = ecu("--config " + kConfig + " --can chassis=can4");
  EXPECT_NE(r.err.find("--can 'chassis=can4': unknown bus 'chassis' (configured: optical, tie_rod, vehicle)"), std::string::npos) << r.err;
  r = ecu("--config " + kConfig + " --replay /nonexistent/x.log");
  EXPECT_NE(r.err.find("--replay '/nonexistent/x.log': cannot open"), std::string::npos) << r.err;
  r = ecu("--config /nonexistent/car.toml --replay x.log");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/nonexistent/car.toml"), std::string::npos) << r.err;
  r = ecu("--config " + kConfig + " --replay a.log --can vehicle=can0");
  EXPECT_NE(r.err.find("expected exactly one of --can and --replay"), std::string::npos) << r.err;
  r = ecu("--config " + kConfig + " --can vehicle=can0 --realtime");
  EXPECT_NE(r.err.find("--realtime: only with --replay"), std::string::npos) << r.err;
  r = ecu("--frobnicate");
  EXPECT_NE(r.err.find("unknown argument '--frobnicate'"), std::string::npos) << r.err;
  r = ecu("--config");
  EXPECT_NE(r.err.find("--config: expected a value"), std::string::npos) << r.err;
}
