// The live loop (tyrefric-ecu --can) without PF_CAN: over the SocketCAN reader's socketpair
// seam (SocketCanReader::adopt) and over a FrameSource test double where the seam cannot
// produce the state (a link that comes back up, our own looped-back frames: AF_UNIX never
// sets MSG_DONTROUTE). What it shows: each bus' `fd` key reaches the reader, a lost link
// flags its bus' inputs, a link that comes back up restarts the bus-state model (bus-off
// clears), our own frames are not decoded as others' data, and our own SYNC still times
// the tie-rod PDOs.
#include <gtest/gtest.h>

#include <linux/can.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "handmade_log.hpp"
#include "tyrefric/can/bus_state.hpp"
#include "tyrefric/can/candump_log.hpp"
#include "tyrefric/can/socketcan_reader.hpp"
#include "tyrefric/estimator/schema.hpp"
#include "tyrefric/pipeline/live_loop.hpp"

#include "allocation_counter.hpp"  // the counting operator new (tests/cpp/support/)

using namespace tyrefric;
namespace hml = tyrefric::testing;

namespace {

const std::string kConfigPath = std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/golf_mk5_variant.toml";
constexpr std::int64_t kMs = 1000000;

std::size_t bit(estimator::Signal s) { return static_cast<std::size_t>(s); }

// The hand-made log's frames (handmade_log.hpp), with their bus index and stamps.
std::vector<can::Frame> handmade_frames(const can::SignalSupervisor& sup, double duration_s) {
  hml::LogPlan plan;
  plan.duration_s = duration_s;
  std::vector<can::Frame> frames;
  for (const auto& line : hml::handmade_lines(plan)) {
    const auto space = line.text.find(' ');
    can::Frame f;
    EXPECT_EQ(can::parse_frame_text(line.text.substr(space + 1), f), can::LineStatus::frame) << line.text;
    f.bus = static_cast<std::uint8_t>(sup.bus_index(line.text.substr(0, space)));
    f.t_ns = line.t_ns;
    frames.push_back(f);
  }
  return frames;
}

// A FrameSource whose frames and per-bus health the test sets.
class ScriptedSource final : public can::FrameSource {
 public:
  explicit ScriptedSource(std::size_t buses) : health_(buses) {}
  std::size_t poll(can::Frame* frames, std::size_t capacity, int, can::PollStatus& status) noexcept override {
    std::size_t n = 0;
    while (n < capacity && !queue_.empty()) frames[n++] = queue_.front(), queue_.pop_front();
    status = n ? can::PollStatus::frames : can::PollStatus::timeout;
    return n;
  }
  std::size_t bus_count() const noexcept override { return health_.size(); }
  const can::BusHealth& health(std::size_t bus) const noexcept override { return health_[bus]; }
  std::deque<can::Frame> queue_;
  std::vector<can::BusHealth> health_;
};

struct Last {
  can::SupervisedSample sample;
  std::size_t estimates = 0;
};

struct Harness {
  pipeline::PipelineConfig cfg = pipeline::load_config(kConfigPath);
  pipeline::CanEstimatorPipeline pipe{cfg};
  Last last;
  std::vector<can::Frame> sent;
  std::int64_t now = hml::kLogStartNs;

  template <class Source>
  void step(pipeline::LiveLoop& loop, Source&) {
    loop.step(
        0, [&]() noexcept { return now; },
        [&](const pipeline::Estimate& e) noexcept {
          last.sample = e.supervised;
          ++last.estimates;
        },
        [&](const can::Frame& f) noexcept { sent.push_back(f); });
  }
  std::size_t bus(const char* interface) const { return static_cast<std::size_t>(pipe.supervisor().bus_index(interface)); }
  // Steps until the source is empty, the clock at the last frame of each batch, then at `end_ns`.
  void run(pipeline::LiveLoop& loop, ScriptedSource& source, std::int64_t end_ns) {
    while (!source.queue_.empty()) {
      now = source.queue_[std::min<std::size_t>(pipeline::LiveLoop::kBatch, source.queue_.size()) - 1].t_ns;
      step(loop, source);
    }
    now = end_ns;
    step(loop, source);
  }
};

can::Frame bus_off_frame(std::size_t bus, std::int64_t t_ns) {
  can::Frame f;
  f.kind = can::FrameKind::error;
  f.id = can::error_class::bus_off;
  f.length = 8;
  f.bus = static_cast<std::uint8_t>(bus);
  f.t_ns = t_ns;
  return f;
}

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace

TEST(LiveOptions, EachBusFdKeyReachesTheReader) {
  // The ECU never set SocketCanOptions::fd: CAN FD frames were dropped live but decoded in replay.
  std::ifstream in(kConfigPath);
  std::stringstream text;
  text << in.rdbuf();
  std::string toml = text.str();
  const std::string section = "[can.buses.optical]";
  const auto at = toml.find(section);
  ASSERT_NE(at, std::string::npos);
  toml.insert(toml.find('\n', at) + 1, "fd = true\n");
  // A copy beside a link to the bundled DBCs (relative DBC names resolve in dbc/ next to it).
  const std::string dir = "/tmp/tyrefric_live_fd_" + std::to_string(::getpid());
  ASSERT_EQ(::mkdir(dir.c_str(), 0700), 0);
  ASSERT_EQ(::symlink((std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc").c_str(), (dir + "/dbc").c_str()), 0);
  const std::string path = dir + "/car.toml";
  std::ofstream(path) << toml;
  pipeline::PipelineConfig cfg = pipeline::load_config(path);
  pipeline::CanEstimatorPipeline pipe(cfg);  // loads the DBCs
  std::remove(path.c_str());
  std::remove((dir + "/dbc").c_str());
  ::rmdir(dir.c_str());
  std::vector<std::string> interfaces;
  for (const auto& b : cfg.can->buses) interfaces.push_back(b.interface);
  const can::SocketCanOptions opts = pipeline::live_options(pipe, interfaces);
  const auto optical = static_cast<std::size_t>(pipe.supervisor().bus_index("optical"));
  ASSERT_EQ(opts.fd.size(), cfg.can->buses.size());
  for (std::size_t b = 0; b < opts.fd.size(); ++b) EXPECT_EQ(opts.fd[b], b == optical) << b;
  EXPECT_EQ(opts.interfaces, interfaces);
  const auto needed = pipe.supervisor().needed_ids();
  ASSERT_EQ(opts.filters.size(), needed.size());
  for (std::size_t b = 0; b < needed.size(); ++b) {
    ASSERT_EQ(opts.filters[b].size(), needed[b].size()) << b;
    for (std::size_t k = 0; k < needed[b].size(); ++k) EXPECT_EQ(opts.filters[b][k].id, needed[b][k].id) << b;
  }
  EXPECT_EQ(opts.timestamps, can::TimestampMode::software);
  EXPECT_THROW(pipeline::live_options(pipe, {"can0"}), std::invalid_argument);

  // Through the seam with these options: an FD frame arrives on the optical bus only.
  std::vector<int> readers, writers;
  for (std::size_t b = 0; b < cfg.can->buses.size(); ++b) {
    int sv[2];
    ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    readers.push_back(sv[0]), writers.push_back(sv[1]);
  }
  auto reader = can::SocketCanReader::adopt(readers, opts);
  canfd_frame fd{};
  fd.can_id = 0x7E1;
  fd.len = 16;
  for (int w : writers) ASSERT_EQ(::send(w, &fd, sizeof fd, 0), static_cast<ssize_t>(sizeof fd));
  can::Frame frames[8];
  can::PollStatus status;
  std::size_t n = 0;
  for (int tries = 0; tries < 5 && n == 0; ++tries) n += reader->poll(frames, 8, 100, status);
  n += reader->poll(frames + n, 8 - n, 50, status);
  ASSERT_EQ(n, 1u);
  EXPECT_TRUE(frames[0].fd);
  EXPECT_EQ(frames[0].bus, optical);
  for (int w : writers) close(w);
}

TEST(LiveLoop, OverTheSeamAHungUpBusFlagsOnlyItsOwnInputs) {
  // The ECU never passed health().link on: a lost interface showed only as ageing values.
  Harness h;
  const std::size_t buses = h.cfg.can->buses.size();
  std::vector<int> readers, writers;
  for (std::size_t b = 0; b < buses; ++b) {
    int sv[2];
    ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    readers.push_back(sv[0]), writers.push_back(sv[1]);
  }
  can::SocketCanOptions opts;
  auto reader = can::SocketCanReader::adopt(readers, opts);
  pipeline::LiveLoop loop(*reader, h.pipe);
  const auto send_all = [&]() {
    for (const auto& f : handmade_frames(h.pipe.supervisor(), 0.02)) {
      can_frame raw{};
      raw.can_id = f.id;
      raw.len = f.length;
      std::memcpy(raw.data, f.data.data(), f.length);
      ASSERT_EQ(::send(writers[f.bus], &raw, sizeof raw, 0), static_cast<ssize_t>(sizeof raw));
    }
  };
  send_all();
  const std::int64_t start = realtime_ns();
  for (int k = 1; k <= 5; ++k) {
    h.now = start + k * 5 * kMs;  // the frames' stamps are now: let ticks of the 200 Hz grid pass
    h.step(loop, *reader);
  }
  ASSERT_GT(h.last.estimates, 0u);
  const std::size_t optical = h.bus("can1");
  EXPECT_EQ(h.last.sample.quality[bit(estimator::Signal::vx_sensor)] & can::quality::link_down, 0);
  close(writers[optical]);
  writers[optical] = -1;
  for (int k = 0; k < 10 && reader->health(optical).link == can::LinkState::up; ++k) h.step(loop, *reader);
  ASSERT_EQ(reader->health(optical).link, can::LinkState::gone);
  h.now += 5 * kMs;
  h.step(loop, *reader);
  EXPECT_NE(h.last.sample.quality[bit(estimator::Signal::vx_sensor)] & can::quality::link_down, 0);
  EXPECT_NE(h.last.sample.quality[bit(estimator::Signal::vy_sensor)] & can::quality::link_down, 0);
  EXPECT_EQ(h.last.sample.quality[bit(estimator::Signal::ay)] & can::quality::link_down, 0);
  for (int w : writers) {
    if (w >= 0) close(w);
  }
}

TEST(LiveLoop, ALinkThatComesBackUpRestartsItsBusState) {
  // After ip link set down/up Linux sends no CAN_ERR_RESTARTED: the supervisor's bus-off
  // stayed set for ever. The seam cannot bring an adopted socket back up: a test double.
  Harness h;
  ScriptedSource source(h.cfg.can->buses.size());
  pipeline::LiveLoop loop(source, h.pipe);
  const std::size_t vehicle = h.bus("can0");
  for (const auto& f : handmade_frames(h.pipe.supervisor(), 0.1)) source.queue_.push_back(f);
  source.queue_.push_back(bus_off_frame(vehicle, hml::kLogStartNs + 100 * kMs));
  h.run(loop, source, hml::kLogStartNs + 100 * kMs);
  ASSERT_EQ(h.pipe.supervisor().bus_state(vehicle).state(), can::BusState::bus_off);

  source.health_[vehicle].link = can::LinkState::down;
  h.now += 10 * kMs;
  h.step(loop, source);
  EXPECT_NE(h.last.sample.quality[bit(estimator::Signal::ay)] & can::quality::link_down, 0);
  EXPECT_EQ(h.pipe.supervisor().bus_state(vehicle).state(), can::BusState::bus_off);

  source.health_[vehicle].link = can::LinkState::up;
  h.now += 10 * kMs;
  const std::int64_t up_ns = h.now;
  h.step(loop, source);
  EXPECT_EQ(h.pipe.supervisor().bus_state(vehicle).state(), can::BusState::error_active);
  EXPECT_EQ(h.pipe.supervisor().bus_state(vehicle).last_change_ns(), up_ns);

  // Fresh frames after the bus-off hold-off (bus_off_holdoff_s = 0.5): every flag clears.
  for (const auto& f : handmade_frames(h.pipe.supervisor(), 0.7)) {
    can::Frame g = f;
    g.t_ns += up_ns - hml::kLogStartNs;
    source.queue_.push_back(g);
  }
  h.run(loop, source, up_ns + 690 * kMs);
  const std::uint16_t q = h.last.sample.quality[bit(estimator::Signal::ay)];
  EXPECT_EQ(q, 0) << "quality 0x" << std::hex << q;
}

TEST(LiveLoop, OurOwnFramesAreNotDecodedAsOthersButOurSyncTimesThePdo) {
  Harness h;
  ScriptedSource source(h.cfg.can->buses.size());
  pipeline::LiveLoop loop(source, h.pipe);
  const auto frames = handmade_frames(h.pipe.supervisor(), 0.012);
  // Our own copy of ESC_Dynamics (e.g. an echo of what we sent): not the ESC's data.
  for (const auto& f : frames) {
    if (f.id != 0x101) continue;
    can::Frame own = f;
    own.local = true;
    source.queue_.push_back(own);
  }
  h.now = hml::kLogStartNs + 11 * kMs;
  h.step(loop, source);
  EXPECT_NE(h.last.sample.quality[bit(estimator::Signal::ay)] & can::quality::never_received, 0);
  EXPECT_EQ(h.pipe.supervisor().counters().local_frames, 2u);
  // The same frames from the bus are taken.
  for (const auto& f : frames) {
    if (f.id == 0x101) source.queue_.push_back(f);
  }
  h.now = hml::kLogStartNs + 15 * kMs;  // the next tick (200 Hz grid)
  h.step(loop, source);
  EXPECT_NEAR(h.last.sample.value[bit(estimator::Signal::ay)], 2.5, 1e-12)
      << "decode errors " << h.pipe.supervisor().counters().decode_errors << ", unknown ids "
      << h.pipe.supervisor().counters().unknown_ids << ", frames " << h.pipe.supervisor().counters().frames << ", estimates "
      << h.last.estimates << ", tick " << h.last.sample.t_ns - hml::kLogStartNs;

  // Our own SYNC (the master's, looped back) latches the next tie-rod PDO's time stamp.
  const std::size_t tie_rod = h.bus("can2");
  const std::int64_t t0 = h.now + 1 * kMs;
  auto frame = [&](std::uint32_t id, std::vector<std::uint8_t> bytes, std::int64_t t, bool local) {
    can::Frame f;
    f.id = id;
    f.length = static_cast<std::uint8_t>(bytes.size());
    for (std::size_t k = 0; k < bytes.size(); ++k) f.data[k] = bytes[k];
    f.bus = static_cast<std::uint8_t>(tie_rod);
    f.t_ns = t;
    f.local = local;
    return f;
  };
  source.queue_.push_back(frame(0x701, {0x05}, t0, false));
  source.queue_.push_back(frame(0x181, {0x03}, t0 + 10000, false));
  source.queue_.push_back(frame(0x080, {}, t0 + 100000, true));
  source.queue_.push_back(frame(0x281, {0x00, 0x10, 0x00, 0xF0, 0, 0, 0, 0}, t0 + 300000, false));
  h.now = t0 + 400000;
  h.step(loop, source);
  const can::TieRodChannel* channel = h.pipe.supervisor().tie_rod();
  ASSERT_NE(channel, nullptr);
  EXPECT_EQ(channel->latest().t_ns, t0 + 100000);  // the SYNC's stamp, not the PDO's
  EXPECT_EQ(channel->latest().flags[0] & can::tie_rod_flag::no_sync, 0);
}

TEST(LiveLoop, NoAllocationInTheLoopOverTheSeam) {
  // poll (recvmmsg, stamps, merge), decode, supervise, link change, ticks, master frames.
  Harness h;
  h.sent.reserve(4096);
  std::vector<int> readers, writers;
  for (std::size_t b = 0; b < h.cfg.can->buses.size(); ++b) {
    int sv[2];
    ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    readers.push_back(sv[0]), writers.push_back(sv[1]);
  }
  auto reader = can::SocketCanReader::adopt(readers, {});
  pipeline::LiveLoop loop(*reader, h.pipe);
  std::vector<can_frame> raw;
  std::vector<std::size_t> raw_bus;
  for (const auto& f : handmade_frames(h.pipe.supervisor(), 0.05)) {
    can_frame r{};
    r.can_id = f.id;
    r.len = f.length;
    std::memcpy(r.data, f.data.data(), f.length);
    raw.push_back(r), raw_bus.push_back(f.bus);
  }
  const std::int64_t start = realtime_ns();
  h.now = start;
  h.step(loop, *reader);  // start-up
  const long before = tyrefric::testing::allocation_count();
  for (std::size_t k = 0; k < raw.size(); ++k) {
    ASSERT_EQ(::send(writers[raw_bus[k]], &raw[k], sizeof raw[k], 0), static_cast<ssize_t>(sizeof raw[k]));
    // The frames carry the kernel's software stamps (CLOCK_REALTIME at send): the loop's clock must
    // not fall behind them on a loaded machine, or the grid sees frames from its future.
    if (k % 16 == 15) h.now = std::max(h.now + kMs, realtime_ns()), h.step(loop, *reader);
  }
  close(writers[h.bus("can1")]);  // a link lost in the loop
  // 40 ticks of at least 1 ms: the grid's count below does not hang on where its 5 ms points fall
  // (with 20 it came out 4 once in a CI run under ASan), and the inputs stay fresher than 0.1 s.
  for (int k = 0; k < 40; ++k) h.now = std::max(h.now + kMs, realtime_ns()), h.step(loop, *reader);
  const long during = tyrefric::testing::allocation_count() - before;
  EXPECT_EQ(during, 0) << "heap allocations in the live loop";
  EXPECT_EQ(reader->health(h.bus("can1")).link, can::LinkState::gone);
  EXPECT_GE(h.last.estimates, 5u);  // about 50 ms of a 200 Hz grid
  EXPECT_FALSE(h.sent.empty()) << "the CANopen master's NMT/SYNC frames";
  for (std::size_t b = 0; b < writers.size(); ++b) {
    if (b != h.bus("can1")) close(writers[b]);
  }
}
