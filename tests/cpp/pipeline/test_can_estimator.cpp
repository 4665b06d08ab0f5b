// The CAN → estimator pipeline over hand-made candump logs of the bundled DBCs: the
// SensorSample fields equal the physical values encoded by hand (handmade_log.hpp), stale
// and silent inputs raise stale_input, reordered time stamps are counted and do not break
// the grid, and the loop allocates nothing after start-up.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <fstream>
#include <sstream>
#include <unistd.h>
#include <limits>
#include <string>
#include <vector>

#include "handmade_log.hpp"
#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/pipeline/can_estimator.hpp"
#include "tyrefric/pipeline/candump_replay.hpp"
#include "tyrefric/pipeline/estimate_output.hpp"
#include "tyrefric/pipeline/replay_loop.hpp"

#include "allocation_counter.hpp"  // the counting operator new (tests/cpp/support/)

using namespace tyrefric;
namespace hml = tyrefric::testing;
using tyrefric::testing::kLogStartNs;
using tyrefric::testing::kPi;

namespace {

const std::string kConfigPath = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml";
constexpr std::int64_t kMs = 1000000;

std::string temp_path(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/tyrefric_pipeline_" + name + "_" + std::to_string(::getpid()) + ".log";
}

struct Row {
  can::SupervisedSample supervised;
  estimator::SensorSample input;
  estimator::FrictionState state;
};

struct Replayed {
  std::vector<Row> rows;
  can::SupervisorCounters supervisor;
  pipeline::PipelineCounters pipeline;
};

Replayed replay(const std::string& path, const std::vector<pipeline::ReplayLog>& logs = {}) {
  const pipeline::PipelineConfig cfg = pipeline::load_config(kConfigPath);
  pipeline::CanEstimatorPipeline p(cfg);
  pipeline::CandumpReplay r(logs.empty() ? std::vector<pipeline::ReplayLog>{{path, -1}} : logs, *cfg.can);
  Replayed run;
  run.rows.reserve(4000);
  pipeline::run_replay(r, p, [&](const pipeline::Estimate& e) noexcept { run.rows.push_back({e.supervised, e.input, e.state}); });
  run.supervisor = p.supervisor().counters();
  run.pipeline = p.counters();
  return run;
}

const Row& row_at(const Replayed& run, std::int64_t t_ns) {
  for (const auto& r : run.rows) {
    if (r.supervised.t_ns == t_ns) return r;
  }
  ADD_FAILURE() << "no tick at " << t_ns;
  return run.rows.front();
}

std::size_t bit(estimator::Signal s) { return static_cast<std::size_t>(s); }

}  // namespace

TEST(EstimatorFeed, MapsEveryFieldAgeAndBit) {
  can::SupervisedSample s;
  s.t_ns = 1234567890123;
  double v = 1.0;
  // Every channel but the time and drive_torque mapped (drive_torque: not available = NaN).
  for (std::size_t i = 1; i < estimator::kSignalCount; ++i) {
    s.value[i] = v++;
    if (i != pipeline::channel(estimator::Signal::drive_torque)) s.mapped |= 1u << i;
  }
  s.stale_signals = (1u << pipeline::channel(estimator::Signal::vy_sensor)) | (1u << pipeline::channel(estimator::Signal::arm_angle_fr));
  for (std::size_t i = 0; i < estimator::kSignalCount; ++i) s.age_ns[i] = static_cast<std::int64_t>(i) * 1000;
  s.age_ns[3] = std::numeric_limits<std::int64_t>::max();  // never received
  const estimator::SensorSample e = pipeline::to_sensor_sample(s);
  EXPECT_DOUBLE_EQ(e.t, 1234.567890123);
  EXPECT_EQ(e.steering_wheel_angle, 1.0);
  EXPECT_EQ(e.ay, 2.0);
  EXPECT_EQ(e.yaw_rate, 3.0);
  EXPECT_EQ(e.vx_sensor, 4.0);
  EXPECT_EQ(e.vy_sensor, 5.0);
  EXPECT_EQ(e.tie_rod_force_fl, 6.0);
  EXPECT_EQ(e.tie_rod_force_fr, 7.0);
  EXPECT_EQ(e.arm_angle_fl, 8.0);
  EXPECT_EQ(e.arm_angle_fr, 9.0);
  EXPECT_EQ(e.wheel_speed_fl, 10.0);
  EXPECT_EQ(e.wheel_speed_rr, 13.0);
  EXPECT_TRUE(std::isnan(e.drive_torque));
  s.mapped |= 1u << pipeline::channel(estimator::Signal::drive_torque);
  EXPECT_EQ(pipeline::to_sensor_sample(s).drive_torque, 14.0);
  EXPECT_EQ(e.stale_signals, estimator::signal_bit(estimator::Signal::vy_sensor) |
                                 estimator::signal_bit(estimator::Signal::arm_angle_fr));
  EXPECT_DOUBLE_EQ(e.age_s[2], 2e-6);
  EXPECT_DOUBLE_EQ(e.age_s[3], 9223372036.854775807);
  EXPECT_TRUE(std::isfinite(e.age_s[3]));
}

TEST(Pipeline, HandMadeLogGivesTheEncodedPhysicalValues) {
  const std::string path = temp_path("values");
  hml::write_log(path, hml::handmade_lines({}));
  const Replayed run = replay(path);
  std::remove(path.c_str());
  // 200 Hz grid from the first frame (t = start, on the grid) to the last (999.9 ms).
  ASSERT_EQ(run.rows.size(), 200u);
  EXPECT_EQ(run.rows[1].supervised.t_ns - run.rows[0].supervised.t_ns, 5 * kMs);
  EXPECT_EQ(run.supervisor.decode_errors, 0u);
  EXPECT_EQ(run.supervisor.checksum_failures, 0u);
  EXPECT_EQ(run.supervisor.counter_gaps, 0u);
  // At 500 ms every input has been received and is fresh.
  const Row& r = row_at(run, kLogStartNs + 500 * kMs);
  const estimator::SensorSample& s = r.input;
  EXPECT_DOUBLE_EQ(s.t, static_cast<double>(kLogStartNs + 500 * kMs) * 1e-9);
  EXPECT_NEAR(s.steering_wheel_angle, 10.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(s.ay, 2.5, 1e-12);
  EXPECT_NEAR(s.yaw_rate, 10.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(s.vx_sensor, 20.0, 1e-12);
  EXPECT_NEAR(s.vy_sensor, -1.0, 1e-12);
  EXPECT_NEAR(s.tie_rod_force_fl, 1250.0, 1e-9);
  EXPECT_NEAR(s.tie_rod_force_fr, -1250.0, 1e-9);
  EXPECT_NEAR(s.arm_angle_fl, 1.25 * kPi / 180.0, 1e-9);
  EXPECT_NEAR(s.arm_angle_fr, -1.25 * kPi / 180.0, 1e-9);
  EXPECT_NEAR(s.wheel_speed_fl, 1000.0 * 2.0 * kPi / 60.0, 1e-9);
  EXPECT_NEAR(s.wheel_speed_rr, 1000.0 * 2.0 * kPi / 60.0, 1e-9);
  EXPECT_EQ(s.stale_signals, 0u) << "quality of the inputs is not clean";
  // Ages: the ESC_Dynamics frame of 490.3 ms with its 5 ms latency is 14.7 ms old at 500 ms.
  EXPECT_NEAR(s.age_s[bit(estimator::Signal::ay)], 14.7e-3, 1e-9);
  EXPECT_NEAR(s.age_s[bit(estimator::Signal::vx_sensor)], (500.0 - 496.7 + 1.0) * 1e-3, 1e-9);
  EXPECT_FALSE(estimator::has(r.state.vehicle.flags, estimator::Flag::stale_input));
  EXPECT_FALSE(estimator::has(r.state.fl.flags, estimator::Flag::stale_input));
  // Before anything arrived the inputs are stale and the estimator says so.
  EXPECT_NE(run.rows.front().input.stale_signals, 0u);
  EXPECT_TRUE(estimator::has(run.rows.front().state.vehicle.flags, estimator::Flag::stale_input));
}

TEST(Pipeline, AStaleSignalSetsStaleInput) {
  // The optical sensor stops at 400 ms; its timeout is 20 ms.
  hml::LogPlan plan;
  plan.present = [](const char* stream, double t) { return std::string(stream) != "s350" || t < 0.4; };
  const std::string path = temp_path("stale");
  hml::write_log(path, hml::handmade_lines(plan));
  const Replayed run = replay(path);
  std::remove(path.c_str());
  const auto vx = estimator::signal_bit(estimator::Signal::vx_sensor);
  const Row& before = row_at(run, kLogStartNs + 395 * kMs);
  EXPECT_EQ(before.input.stale_signals, 0u);
  const Row& after = row_at(run, kLogStartNs + 450 * kMs);
  EXPECT_EQ(after.input.stale_signals, vx | estimator::signal_bit(estimator::Signal::vy_sensor));
  EXPECT_TRUE(estimator::has(after.state.vehicle.flags, estimator::Flag::stale_input));
  EXPECT_TRUE(std::isfinite(after.state.fl.mu_potential));
  // Last value held, 450 - 396.7 + 1 ms old.
  EXPECT_NEAR(after.input.vx_sensor, 20.0, 1e-12);
  EXPECT_NEAR(after.input.age_s[bit(estimator::Signal::vx_sensor)], 54.3e-3, 1e-9);
  EXPECT_EQ(run.pipeline.stale_onsets[bit(estimator::Signal::vx_sensor)], 2u);  // at start, at 400 ms
}

TEST(Pipeline, ASilentBusMakesEverythingOnItStale) {
  // The vehicle bus (can0) is silent from 300 to 600 ms, the other buses carry on.
  hml::LogPlan plan;
  plan.present = [](const char* stream, double t) {
    const std::string s(stream);
    const bool vehicle = s == "sas" || s == "dyn" || s == "ws";
    return !(vehicle && t >= 0.3 && t < 0.6);
  };
  const std::string path = temp_path("silent");
  hml::write_log(path, hml::handmade_lines(plan));
  const Replayed run = replay(path);
  std::remove(path.c_str());
  const Row& during = row_at(run, kLogStartNs + 500 * kMs);
  for (auto sig : {estimator::Signal::steering_wheel_angle, estimator::Signal::ay, estimator::Signal::yaw_rate,
                   estimator::Signal::wheel_speed_fl, estimator::Signal::wheel_speed_rr}) {
    EXPECT_TRUE(during.input.stale_signals & estimator::signal_bit(sig)) << estimator::to_string(sig);
  }
  EXPECT_FALSE(during.input.stale_signals & estimator::signal_bit(estimator::Signal::vx_sensor));
  EXPECT_FALSE(during.input.stale_signals & estimator::signal_bit(estimator::Signal::tie_rod_force_fl));
  EXPECT_TRUE(estimator::has(during.state.vehicle.flags, estimator::Flag::stale_input));
  // Recovered after recovery_frames (3) good frames of each message (wheel speeds: 20 ms each).
  const Row& later = row_at(run, kLogStartNs + 700 * kMs);
  EXPECT_EQ(later.input.stale_signals, 0u);
  EXPECT_FALSE(estimator::has(later.state.vehicle.flags, estimator::Flag::stale_input));
}

TEST(Pipeline, ReorderedTimeStampsAreCountedAndTheGridStaysMonotonic) {
  std::vector<hml::LogLine> lines = hml::handmade_lines({});
  // Move an ESC_Dynamics frame of 200.3 ms 30 lines later (it arrives late, stamped earlier).
  std::size_t k = 0;
  while (lines[k].t_ns != kLogStartNs + 200 * kMs + 300000) ++k;
  const hml::LogLine moved = lines[k];
  lines.erase(lines.begin() + static_cast<long>(k));
  lines.insert(lines.begin() + static_cast<long>(k + 30), moved);
  const std::string path = temp_path("reordered");
  hml::write_log(path, lines);
  const Replayed run = replay(path);
  std::remove(path.c_str());
  EXPECT_GE(run.supervisor.time_reversals, 1u);
  EXPECT_EQ(run.rows.size(), 200u);
  for (std::size_t i = 1; i < run.rows.size(); ++i) {
    ASSERT_EQ(run.rows[i].supervised.t_ns - run.rows[i - 1].supervised.t_ns, 5 * kMs) << i;
    ASSERT_TRUE(std::isfinite(run.rows[i].state.fl.mu_potential));
  }
  // After the late frame the inputs still have sane (non-negative) ages and the same value.
  const Row& r = row_at(run, kLogStartNs + 215 * kMs);
  EXPECT_GE(r.input.age_s[bit(estimator::Signal::ay)], 0.0);
  EXPECT_NEAR(r.input.ay, 2.5, 1e-12);
}

TEST(Pipeline, DropCountLinesFlagTheirBus) {
  std::vector<hml::LogLine> lines = hml::handmade_lines({});
  std::size_t k = 0;
  while (lines[k].t_ns < kLogStartNs + 300 * kMs) ++k;
  const std::string path = temp_path("drops");
  std::FILE* f = std::fopen(path.c_str(), "w");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i == k) std::fputs("DROPCOUNT: dropped 7 CAN frames on 'can1' socket (total drops 7)\n", f);
    std::fputs(hml::format_line(lines[i]).c_str(), f);
  }
  std::fclose(f);
  const Replayed run = replay(path);
  std::remove(path.c_str());
  const pipeline::PipelineConfig cfg = pipeline::load_config(kConfigPath);
  ASSERT_EQ(cfg.can->buses[0].name, "optical");
  EXPECT_EQ(run.pipeline.drops_per_bus[0], 7u);
  EXPECT_EQ(run.pipeline.drops_per_bus[1] + run.pipeline.drops_per_bus[2], 0u);
  // Inside the kernel-drop hold-off (0.1 s) the optical inputs are flagged, the others not.
  const Row& r = row_at(run, kLogStartNs + 350 * kMs);
  EXPECT_EQ(r.supervised.quality[bit(estimator::Signal::vx_sensor)] & can::quality::kernel_drop, can::quality::kernel_drop);
  EXPECT_TRUE(r.input.stale_signals & estimator::signal_bit(estimator::Signal::vx_sensor));
  EXPECT_FALSE(r.input.stale_signals & estimator::signal_bit(estimator::Signal::ay));
  EXPECT_TRUE(estimator::has(r.state.vehicle.flags, estimator::Flag::stale_input));
  EXPECT_EQ(row_at(run, kLogStartNs + 600 * kMs).input.stale_signals, 0u);
}

TEST(Pipeline, PerBusFilesAreMergedByTime) {
  const std::vector<hml::LogLine> all = hml::handmade_lines({});
  std::vector<hml::LogLine> vehicle, rest;
  for (const auto& l : all) (l.text.rfind("can0", 0) == 0 ? vehicle : rest).push_back(l);
  // The vehicle bus' file uses another interface name: the mapping pins it to the bus.
  for (auto& l : vehicle) l.text.replace(0, 4, "slcan7");
  const std::string a = temp_path("bus_vehicle"), b = temp_path("bus_rest");
  hml::write_log(a, vehicle);
  hml::write_log(b, rest);
  const pipeline::PipelineConfig cfg = pipeline::load_config(kConfigPath);
  auto logs = pipeline::logs_by_bus_name(*cfg.can, {{"vehicle", a}});
  logs.push_back({b, -1});
  const Replayed split = replay("", logs);
  const std::string c = temp_path("bus_all");
  hml::write_log(c, all);
  const Replayed whole = replay(c);
  for (const auto& p : {a, b, c}) std::remove(p.c_str());
  ASSERT_EQ(split.rows.size(), whole.rows.size());
  for (std::size_t i = 0; i < whole.rows.size(); ++i) {
    ASSERT_EQ(split.rows[i].state.fl.mu_potential, whole.rows[i].state.fl.mu_potential) << i;
    ASSERT_EQ(split.rows[i].input.stale_signals, whole.rows[i].input.stale_signals) << i;
  }
  try {
    pipeline::logs_by_bus_name(*cfg.can, {{"chassis", a}});
    ADD_FAILURE() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "log for bus 'chassis': expected one of the configured buses (optical, tie_rod, vehicle)");
  }
}

TEST(Pipeline, NoAllocationInTheLoopAfterStartUp) {
  const std::string path = temp_path("alloc");
  hml::LogPlan plan;
  plan.duration_s = 2.0;
  plan.present = [](const char* stream, double t) { return std::string(stream) != "s350" || t < 1.0 || t > 1.5; };
  hml::write_log(path, hml::handmade_lines(plan));
  const pipeline::PipelineConfig cfg = pipeline::load_config(kConfigPath);
  pipeline::CanEstimatorPipeline p(cfg);
  pipeline::CandumpReplay r({{path, -1}}, *cfg.can);
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  pipeline::CsvEstimateWriter csv(out);
  const can::Database out_dbc = can::load_dbc(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc/estimator_output.dbc");
  pipeline::EstimateFrameEncoder encoder(out_dbc);
  std::uint64_t frames_out = 0, rows = 0;
  bool ok = true;
  auto sink = [&](const pipeline::Estimate& e) noexcept {
    ok = csv.write(e.state) && ok;
    can::Frame f[2];
    frames_out += encoder.encode(e.state, e.supervised.t_ns, f);
    ++rows;
  };
  can::Frame f;
  std::size_t bus = 0;
  std::uint64_t dropped = 0;
  // Start-up: the first frame (buffers, file open).
  ASSERT_EQ(r.next(f, bus, dropped), pipeline::ReplayItem::frame);
  p.push(f, sink);
  const long before = tyrefric::testing::allocation_count();
  std::int64_t last = f.t_ns;
  for (;;) {
    const auto item = r.next(f, bus, dropped);
    if (item == pipeline::ReplayItem::end) break;
    if (item == pipeline::ReplayItem::frame) {
      last = f.t_ns;
      p.push(f, sink);
    }
  }
  p.advance_to(last, sink);
  const long during = tyrefric::testing::allocation_count() - before;
  std::fclose(out);
  std::remove(path.c_str());
  EXPECT_EQ(during, 0) << "heap allocations in the replay/decode/supervise/estimate/write loop";
  EXPECT_TRUE(ok);
  EXPECT_EQ(rows, 400u);
  EXPECT_EQ(frames_out, 2u * 100u);  // 50 Hz, two messages
  EXPECT_GT(p.counters().stale_periods, 1u);
}

TEST(EstimateOutput, FramesDecodeToTheStateWithinTheDbcSteps) {
  const can::Database db = can::load_dbc(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc/estimator_output.dbc");
  pipeline::EstimateFrameEncoder encoder(db);
  estimator::FrictionState st;
  st.fl.mu_potential = 0.8123, st.fl.mu_potential_std = 0.0456, st.fl.mu_used = 0.4321, st.fl.adhesion_fraction = 0.5;
  st.fl.flags = 0x1021, st.fl.time_since_update = 7.0;  // saturates at 1.5 s
  st.fr.mu_potential = 1.1, st.fr.flags = 0x20;
  can::Frame f[2];
  ASSERT_EQ(encoder.encode(st, 0, f), 2u);
  EXPECT_EQ(encoder.encode(st, 10 * kMs, f + 0), 0u);  // 20 ms cycle
  ASSERT_EQ(encoder.encode(st, 20 * kMs, f), 2u);
  EXPECT_EQ(f[0].id, 0x3A0u);
  EXPECT_EQ(f[1].id, 0x3A1u);
  // FL: mu 812 (12 bit at 0), std 46 (10 bit at 12), used 432 (12 bit at 22), lambda 100
  // (8 bit at 34), flags 0x1021 & 0xFFF = 0x021 (12 bit at 42), valid 1 (estimate_invalid
  // clear, bit 54), fault 1 (stale_input = bit 5 is a fault, bit 55), counter 1 (second
  // frame, 4 bit at 56), since 15.
  const std::uint64_t expected = 812ull | (46ull << 12) | (432ull << 22) | (100ull << 34) | (0x021ull << 42) |
                                 (1ull << 54) | (1ull << 55) | (1ull << 56) | (15ull << 60);
  std::uint64_t got = 0;
  for (int i = 0; i < 8; ++i) got |= static_cast<std::uint64_t>(f[0].data[i]) << (8 * i);
  EXPECT_EQ(got, expected);
  EXPECT_EQ(f[1].data[0] | ((f[1].data[1] & 0x0F) << 8), 1100);
}

TEST(EstimateOutput, CsvHeaderAndLine) {
  std::FILE* out = std::tmpfile();
  pipeline::CsvEstimateWriter csv(out);
  ASSERT_TRUE(csv.write_header());
  estimator::FrictionState st;
  st.t = 1.5;
  st.fl.mu_potential = 0.25;
  st.fr.flags = 33;
  ASSERT_TRUE(csv.write(st));
  std::rewind(out);
  char buf[8192];
  ASSERT_NE(std::fgets(buf, sizeof buf, out), nullptr);
  const std::string header(buf);
  EXPECT_EQ(header.rfind("t,mu_potential_fl,mu_potential_fr,", 0), 0u);
  EXPECT_NE(header.find(",yaw_acceleration,flags_fl,flags_fr,vehicle_flags\n"), std::string::npos);
  ASSERT_NE(std::fgets(buf, sizeof buf, out), nullptr);
  const std::string line(buf);
  EXPECT_EQ(line.rfind("1.5,0.25,0,", 0), 0u);
  EXPECT_NE(line.find(",0,33,0\n"), std::string::npos);
  std::fclose(out);
}

// The CSV's numbers (std::to_chars, shortest) read back as exactly the doubles written, and as
// exactly what the earlier "%.17g" text read back as, for every column: random values of every
// magnitude, integers, signed zeros, subnormals, the extremes, infinities and NaN.
TEST(EstimateOutput, CsvNumbersReadBackAsTheSameDoubles) {
  std::mt19937_64 rng(17);
  const double specials[] = {0.0, -0.0, 1.0, -1.5, 0.1, 1e-300, 4.9406564584124654e-324, 2.2250738585072014e-308,
                             1.7976931348623157e308, 123456789012345678.0, 1e16, 1e-5, 0.30000000000000004,
                             std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()};
  auto draw = [&](int k) {
    if (k % 5 == 0) return specials[rng() % (sizeof specials / sizeof specials[0])];
    std::uint64_t bits = rng();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return std::isfinite(d) ? d : std::ldexp(static_cast<double>(rng() % 1000000), -static_cast<int>(rng() % 40));
  };
  for (int trial = 0; trial < 200; ++trial) {
    estimator::FrictionState st;
    int k = trial;
    st.t = draw(k++);
#define TYREFRIC_X(name, unit, can_signal, doc) st.fl.name = draw(k++), st.fr.name = draw(k++);
    TYREFRIC_WHEEL_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
#define TYREFRIC_X(name, unit, doc) st.vehicle.name = draw(k++);
    TYREFRIC_VEHICLE_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
    st.fl.flags = static_cast<std::uint32_t>(rng()), st.fr.flags = 0, st.vehicle.flags = 0xFFFFFFFFu;
    std::FILE* out = std::tmpfile();
    ASSERT_NE(out, nullptr);
    pipeline::CsvEstimateWriter csv(out);
    ASSERT_TRUE(csv.write(st));
    std::rewind(out);
    char buf[16384];
    ASSERT_NE(std::fgets(buf, sizeof buf, out), nullptr);
    std::fclose(out);
    const char* p = buf;
    for (std::size_t i = 0; i < estimator::kOutputColumnCount; ++i) {
      const auto& c = estimator::kOutputColumns[i];
      char* stop = nullptr;
      const double got = std::strtod(p, &stop);
      ASSERT_EQ(*stop, i + 1 < estimator::kOutputColumnCount ? ',' : '\n') << c.name;
      if (c.kind == estimator::ColumnKind::flags) {
        EXPECT_EQ(std::strtoull(p, nullptr, 10), c.flags(st)) << c.name;
      } else {
        const double want = c.value(st);
        char old[64];
        std::snprintf(old, sizeof old, "%.17g", want);
        const double before = std::strtod(old, nullptr);
        if (std::isnan(want)) {
          EXPECT_TRUE(std::isnan(got) && std::isnan(before)) << c.name;
        } else {
          EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0) << c.name << ": " << std::string(p, static_cast<const char*>(stop)) << " vs " << old;
          EXPECT_EQ(std::memcmp(&got, &before, sizeof got), 0) << c.name << ": " << std::string(p, static_cast<const char*>(stop)) << " vs " << old;
        }
      }
      p = stop + 1;
    }
  }
}

TEST(PipelineConfig, DriveTorqueCanComeFromTheCanConfiguration) {
  // Every input of the schema is mappable, drive_torque included (here, for the test, carried
  // by ESC_Dynamics.LongitudinalAcceleration: 1.5 m/s^2 raw x gain 100 = 150 N m).
  std::ifstream in(kConfigPath);
  std::stringstream text;
  text << in.rdbuf()
       << "\n[can.signals.drive_torque]\nbus = \"vehicle\"\nmessage = \"ESC_Dynamics\"\n"
          "signal = \"LongitudinalAcceleration\"\nunit = \"-\"\ngain = 100.0\n";
  const std::string dbc = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc";
  const pipeline::PipelineConfig with_torque = pipeline::load_config_string(text.str(), "torque.toml", dbc);
  const pipeline::PipelineConfig without = pipeline::load_config(kConfigPath);
  can::Frame f;
  f.id = 0x101, f.length = 8, f.bus = 2;  // buses sorted by name: optical, tie_rod, vehicle
  f.t_ns = 1000 * kMs;
  const std::int16_t ax_raw = 1500;
  f.data[4] = static_cast<std::uint8_t>(ax_raw & 0xFF), f.data[5] = static_cast<std::uint8_t>(ax_raw >> 8);
  for (int k = 0; k < 7; ++k) f.data[7] ^= f.data[k];  // DYN_Checksum (xor8)
  for (const auto* cfg : {&with_torque, &without}) {
    pipeline::CanEstimatorPipeline p(*cfg);
    double torque = -1.0;
    auto sink = [&](const pipeline::Estimate& e) noexcept { torque = e.input.drive_torque; };
    p.push(f, sink);
    p.advance_to(f.t_ns + 5 * kMs, sink);
    if (cfg == &with_torque) {
      EXPECT_NEAR(torque, 150.0, 1e-9);
    } else {
      EXPECT_TRUE(std::isnan(torque)) << "not mapped: not available";
    }
  }
}
