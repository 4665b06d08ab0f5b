// SocketCAN reader: datagram and control-message parsing on byte buffers, the real
// receive loop over socketpair(AF_UNIX, SOCK_SEQPACKET), the error kinds, a live vcan
// test where the kernel allows one, and the bus-state model.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "tyrefric/can/socketcan_reader.hpp"

using namespace tyrefric::can;

namespace {

can_frame classic(canid_t id, std::initializer_list<int> bytes) {
  can_frame f{};
  f.can_id = id;
  f.len = static_cast<__u8>(bytes.size());
  int i = 0;
  for (int b : bytes) f.data[i++] = static_cast<__u8>(b);
  return f;
}

struct Pair {
  int reader = -1, writer = -1;
  Pair() {
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv) == 0) reader = sv[0], writer = sv[1];
  }
  ~Pair() {
    if (writer >= 0) close(writer);
  }
  template <typename T>
  void send(const T& value) const {
    ASSERT_EQ(::send(writer, &value, sizeof value, 0), static_cast<ssize_t>(sizeof value));
  }
};

bool kernel_has_pf_can(int* err = nullptr) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    if (err) *err = errno;
    return false;
  }
  close(fd);
  return true;
}

}  // namespace

TEST(Datagram, ClassicExtendedRemoteErrorAndFd) {
  Frame f;
  auto cf = classic(0x123 | CAN_EFF_FLAG, {1, 2, 3});
  ASSERT_TRUE(frame_from_datagram(&cf, sizeof cf, f));
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x123u);
  EXPECT_EQ(f.length, 3);
  EXPECT_EQ(f.data[2], 3);

  cf = classic(0x7FF | CAN_RTR_FLAG, {});
  cf.len = 4;
  ASSERT_TRUE(frame_from_datagram(&cf, sizeof cf, f));
  EXPECT_EQ(f.kind, FrameKind::remote);
  EXPECT_EQ(f.length, 4);

  cf = classic(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0});
  ASSERT_TRUE(frame_from_datagram(&cf, sizeof cf, f));
  EXPECT_EQ(f.kind, FrameKind::error);
  EXPECT_EQ(f.id, static_cast<std::uint32_t>(CAN_ERR_BUSOFF));

  cf = classic(0x10, {1, 2, 3, 4, 5, 6, 7, 8});
  cf.len8_dlc = 0xF;
  ASSERT_TRUE(frame_from_datagram(&cf, sizeof cf, f));
  EXPECT_EQ(f.raw_dlc, 0xF);

  canfd_frame fd{};
  fd.can_id = 0x42;
  fd.len = 12;
  fd.flags = CANFD_BRS;
  fd.data[11] = 0x99;
  ASSERT_TRUE(frame_from_datagram(&fd, sizeof fd, f));
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.fd_flags, kFdBitRateSwitch);
  EXPECT_EQ(f.length, 12);
  EXPECT_EQ(f.data[11], 0x99);
  fd.len = 13;  // not an FD length
  EXPECT_FALSE(frame_from_datagram(&fd, sizeof fd, f));
  EXPECT_FALSE(frame_from_datagram(&cf, 15, f));
  cf.len = 9;
  EXPECT_FALSE(frame_from_datagram(&cf, sizeof cf, f));
}

TEST(ControlMessages, TimestampingAndDropCounterFromBytes) {
  // One buffer with SCM_TIMESTAMPING (3 timespecs), an unrelated IP-level cmsg and
  // SO_RXQ_OVFL, laid out with the CMSG_* macros as the kernel does.
  alignas(cmsghdr) unsigned char buffer[CMSG_SPACE(3 * sizeof(timespec)) + CMSG_SPACE(sizeof(int)) +
                                        CMSG_SPACE(sizeof(std::uint32_t))] = {};
  msghdr msg{};
  msg.msg_control = buffer;
  msg.msg_controllen = sizeof buffer;
  cmsghdr* c = CMSG_FIRSTHDR(&msg);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SO_TIMESTAMPING;
  c->cmsg_len = CMSG_LEN(3 * sizeof(timespec));
  const timespec ts[3] = {{1700000000, 123456789}, {0, 0}, {42, 5}};
  std::memcpy(CMSG_DATA(c), ts, sizeof ts);
  c = CMSG_NXTHDR(&msg, c);
  c->cmsg_level = SOL_IP;
  c->cmsg_type = SO_RXQ_OVFL;  // same number, other level: must be ignored
  c->cmsg_len = CMSG_LEN(sizeof(int));
  const int junk = 999;
  std::memcpy(CMSG_DATA(c), &junk, sizeof junk);
  c = CMSG_NXTHDR(&msg, c);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SO_RXQ_OVFL;
  c->cmsg_len = CMSG_LEN(sizeof(std::uint32_t));
  const std::uint32_t drops = 17;
  std::memcpy(CMSG_DATA(c), &drops, sizeof drops);

  const ReceiveMeta meta = parse_control_messages(msg);
  ASSERT_TRUE(meta.has_software_stamp);
  EXPECT_EQ(meta.software_ns, 1700000000123456789LL);
  ASSERT_TRUE(meta.has_hardware_stamp);
  EXPECT_EQ(meta.hardware_ns, 42000000005LL);
  ASSERT_TRUE(meta.has_drop_counter);
  EXPECT_EQ(meta.drop_counter, 17u);

  Frame f;
  BusClock(TimestampMode::prefer_hardware).stamp(meta, f);
  EXPECT_EQ(f.clock, ClockDomain::hardware);
  EXPECT_EQ(f.t_ns, 42000000005LL);
  BusClock(TimestampMode::software).stamp(meta, f);
  EXPECT_EQ(f.clock, ClockDomain::kernel_software);
  EXPECT_EQ(f.t_ns, 1700000000123456789LL);
}

TEST(ControlMessages, SoftwareOnlyAndTruncated) {
  alignas(cmsghdr) unsigned char buffer[CMSG_SPACE(3 * sizeof(timespec))] = {};
  msghdr msg{};
  msg.msg_control = buffer;
  msg.msg_controllen = sizeof buffer;
  cmsghdr* c = CMSG_FIRSTHDR(&msg);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SO_TIMESTAMPING;
  c->cmsg_len = CMSG_LEN(3 * sizeof(timespec));
  const timespec ts[3] = {{5, 6}, {0, 0}, {0, 0}};  // driver without hardware stamps
  std::memcpy(CMSG_DATA(c), ts, sizeof ts);
  ReceiveMeta meta = parse_control_messages(msg);
  EXPECT_TRUE(meta.has_software_stamp);
  EXPECT_FALSE(meta.has_hardware_stamp);
  Frame f;
  BusClock(TimestampMode::prefer_hardware).stamp(meta, f);
  EXPECT_EQ(f.clock, ClockDomain::kernel_software);
  EXPECT_EQ(f.t_ns, 5000000006LL);
  // A cmsg too short for its type is ignored, not read past its end.
  c->cmsg_len = CMSG_LEN(sizeof(timespec));
  meta = parse_control_messages(msg);
  EXPECT_FALSE(meta.has_software_stamp);
  msghdr empty{};
  EXPECT_FALSE(parse_control_messages(empty).has_drop_counter);
}

TEST(ReceiveLoop, SocketpairCarriesRawFramesOnTwoBuses) {
  Pair bus0, bus1;
  ASSERT_GE(bus0.reader, 0);
  ASSERT_GE(bus1.reader, 0);
  SocketCanOptions options;
  options.batch = 8;
  options.fd = {false, true};
  auto reader = SocketCanReader::adopt({bus0.reader, bus1.reader}, options);
  ASSERT_EQ(reader->bus_count(), 2u);

  bus0.send(classic(0x101, {0xAA, 0xBB}));
  canfd_frame fd{};
  fd.can_id = 0x1ABCDE | CAN_EFF_FLAG;
  fd.len = 16;
  fd.flags = CANFD_BRS | CANFD_ESI;
  fd.data[15] = 0x77;
  bus1.send(fd);
  auto err = classic(CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT, {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 130, 5});
  bus0.send(err);
  const char garbage[5] = {1, 2, 3, 4, 5};
  bus0.send(garbage);

  Frame frames[16];
  PollStatus status;
  std::size_t n = 0;
  for (int tries = 0; tries < 10 && n < 3; ++tries) n += reader->poll(frames + n, 16 - n, 100, status);
  ASSERT_EQ(n, 3u);
  int classic_seen = 0, fd_seen = 0, error_seen = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Frame& f = frames[k];
    EXPECT_EQ(f.clock, ClockDomain::realtime);  // AF_UNIX carries no SO_TIMESTAMPING: CLOCK_REALTIME, not MONOTONIC
    if (f.kind == FrameKind::error) {
      ++error_seen;
      EXPECT_EQ(f.bus, 0);
    } else if (f.fd) {
      ++fd_seen;
      EXPECT_EQ(f.bus, 1);
      EXPECT_TRUE(f.extended);
      EXPECT_EQ(f.id, 0x1ABCDEu);
      EXPECT_EQ(f.length, 16);
      EXPECT_EQ(f.fd_flags, kFdBitRateSwitch | kFdErrorStateIndicator);
      EXPECT_EQ(f.data[15], 0x77);
    } else {
      ++classic_seen;
      EXPECT_EQ(f.bus, 0);
      EXPECT_EQ(f.id, 0x101u);
      EXPECT_EQ(f.data[1], 0xBB);
    }
  }
  EXPECT_EQ(classic_seen + fd_seen + error_seen, 3);
  const BusHealth& h0 = reader->health(0);
  EXPECT_EQ(h0.frames, 1u);
  EXPECT_EQ(h0.error_frames, 1u);
  EXPECT_EQ(h0.malformed, 1u);
  EXPECT_EQ(h0.bus_state.state(), BusState::error_passive);
  EXPECT_TRUE(h0.bus_state.counters_known());
  EXPECT_EQ(h0.bus_state.tx_error_counter(), 130);
  EXPECT_EQ(reader->health(1).frames, 1u);

  // Nothing pending: a zero timeout returns at once.
  EXPECT_EQ(reader->poll(frames, 16, 0, status), 0u);
  EXPECT_EQ(status, PollStatus::timeout);
}

TEST(ReceiveLoop, BatchesAndRespectsCapacity) {
  Pair bus;
  SocketCanOptions options;
  options.batch = 16;
  auto reader = SocketCanReader::adopt({bus.reader}, options);
  for (int k = 0; k < 200; ++k) bus.send(classic(static_cast<canid_t>(k), {k & 0xFF}));
  std::vector<Frame> frames(64);
  PollStatus status;
  const std::size_t first = reader->poll(frames.data(), 50, 100, status);
  EXPECT_EQ(first, 50u);  // capped by the caller's capacity
  EXPECT_EQ(frames[49].id, 49u);
  std::size_t total = first;
  for (int tries = 0; tries < 20 && total < 200; ++tries) total += reader->poll(frames.data(), 64, 100, status);
  EXPECT_EQ(total, 200u);
  EXPECT_EQ(frames[(200 - 50) % 64 == 0 ? 63 : ((200 - 50) % 64) - 1].id, 199u);
  EXPECT_EQ(reader->health(0).frames, 200u);
}

TEST(ReceiveLoop, PeerHangupIsReportedNotFatal) {
  auto* bus = new Pair;
  auto reader = SocketCanReader::adopt({bus->reader}, {});
  delete bus;  // closes the writing end
  Frame frames[4];
  PollStatus status = PollStatus::frames;
  for (int tries = 0; tries < 5 && reader->health(0).link == LinkState::up; ++tries) reader->poll(frames, 4, 50, status);
  EXPECT_EQ(reader->health(0).link, LinkState::gone);
  EXPECT_EQ(reader->health(0).link_losses, 1u);
  EXPECT_EQ(reader->poll(frames, 4, 0, status), 0u);
  EXPECT_EQ(status, PollStatus::degraded);
}

TEST(SocketCanErrors, KernelWithoutPfCanIsReportedDistinctly) {
  int err = 0;
  if (kernel_has_pf_can(&err)) GTEST_SKIP() << "this kernel has PF_CAN; the EAFNOSUPPORT path cannot be exercised here";
  ASSERT_EQ(err, EAFNOSUPPORT) << "socket(PF_CAN) failed with " << std::strerror(err);
  SocketCanOptions options;
  options.interfaces = {"can0"};
  try {
    SocketCanReader reader(options);
    FAIL() << "expected SocketCanError";
  } catch (const SocketCanError& e) {
    EXPECT_EQ(e.kind(), SocketCanErrorKind::no_pf_can);
    EXPECT_EQ(e.error_number(), EAFNOSUPPORT);
    EXPECT_EQ(e.interface(), "can0");
    EXPECT_EQ(std::string(e.what()),
              "CAN interface 'can0': this kernel has no PF_CAN socket support (socket(PF_CAN, SOCK_RAW, CAN_RAW) "
              "failed with EAFNOSUPPORT); load the can and can_raw modules or use a log file");
  }
}

TEST(SocketCanErrors, ErrnoClassification) {
  EXPECT_EQ(classify_errno(EAFNOSUPPORT), SocketCanErrorKind::no_pf_can);
  EXPECT_EQ(classify_errno(ENODEV), SocketCanErrorKind::interface_missing);
  EXPECT_EQ(classify_errno(ENETDOWN), SocketCanErrorKind::interface_down);
  EXPECT_EQ(classify_errno(EPERM), SocketCanErrorKind::permission_denied);
  EXPECT_EQ(classify_errno(EACCES), SocketCanErrorKind::permission_denied);
  EXPECT_EQ(classify_errno(ENOMEM), SocketCanErrorKind::system);
  EXPECT_STREQ(to_string(SocketCanErrorKind::interface_down), "interface_down");
}

TEST(SocketCanErrors, MissingInterface) {
  if (!kernel_has_pf_can()) GTEST_SKIP() << "kernel has no PF_CAN (EAFNOSUPPORT): cannot reach the interface lookup";
  SocketCanOptions options;
  options.interfaces = {"tyrefricnone0"};
  try {
    SocketCanReader reader(options);
    FAIL() << "expected SocketCanError";
  } catch (const SocketCanError& e) {
    EXPECT_EQ(e.kind(), SocketCanErrorKind::interface_missing);
    EXPECT_EQ(std::string(e.what()), "CAN interface 'tyrefricnone0': no such interface");
  }
}

TEST(SocketCanErrors, InvalidOptions) {
  SocketCanOptions options;
  try {
    SocketCanReader reader(options);
    FAIL();
  } catch (const SocketCanError& e) {
    EXPECT_EQ(e.kind(), SocketCanErrorKind::invalid_option);
    EXPECT_EQ(std::string(e.what()), "socketcan.interfaces: expected at least one interface");
  }
  options.interfaces = {"this_name_is_too_long"};
  try {
    SocketCanReader reader(options);
    FAIL();
  } catch (const SocketCanError& e) {
    EXPECT_EQ(std::string(e.what()), "CAN interface 'this_name_is_too_long': expected a name of 1..15 characters");
  }
  options.batch = 0;
  EXPECT_THROW(SocketCanReader::adopt({}, options), SocketCanError);
}

TEST(SocketCanLive, VcanRoundTrip) {
  int err = 0;
  if (!kernel_has_pf_can(&err)) {
    GTEST_SKIP() << "kernel has no PF_CAN (socket(PF_CAN) failed: " << std::strerror(err)
                 << "); the live vcan test needs CAN support in the kernel";
  }
  const char* name = "tyrefricv0";
  if (if_nametoindex(name) == 0 &&
      std::system("ip link add dev tyrefricv0 type vcan 2>/dev/null && ip link set up tyrefricv0 2>/dev/null") != 0) {
    GTEST_SKIP() << "cannot create a vcan interface (needs the vcan module and CAP_NET_ADMIN)";
  }
  SocketCanOptions options;
  options.interfaces = {name};
  options.filters = {{{0x123, false}}};
  SocketCanReader reader(options);
  const int tx = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(tx, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(name));
  ASSERT_EQ(bind(tx, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const auto other = classic(0x124, {1});  // filtered out by the kernel
  const auto wanted = classic(0x123, {9, 8, 7});
  ASSERT_EQ(write(tx, &other, sizeof other), static_cast<ssize_t>(sizeof other));
  ASSERT_EQ(write(tx, &wanted, sizeof wanted), static_cast<ssize_t>(sizeof wanted));
  Frame frames[4];
  PollStatus status;
  std::size_t n = 0;
  for (int tries = 0; tries < 10 && n == 0; ++tries) n = reader.poll(frames, 4, 100, status);
  close(tx);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(frames[0].id, 0x123u);
  EXPECT_EQ(frames[0].clock, ClockDomain::kernel_software);  // vcan has no hardware clock
  EXPECT_GT(reader.receive_buffer_bytes(0), 0);
  std::system("ip link del dev tyrefricv0 2>/dev/null");
}

TEST(BusStateModel, WarningPassiveBusOffRestart) {
  BusStateModel model;
  Frame f;
  f.kind = FrameKind::error;
  f.length = 8;
  f.t_ns = 10;
  f.id = CAN_ERR_CRTL;
  f.data[1] = CAN_ERR_CRTL_RX_WARNING;
  EXPECT_TRUE(model.on_frame(f));
  EXPECT_EQ(model.state(), BusState::error_warning);
  f.t_ns = 20;
  f.data[1] = CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_WARNING;  // most severe wins
  model.on_frame(f);
  EXPECT_EQ(model.state(), BusState::error_passive);
  f.t_ns = 30;
  f.id = CAN_ERR_BUSOFF | CAN_ERR_CNT;
  f.data[1] = 0;
  f.data[6] = 255, f.data[7] = 12;
  model.on_frame(f);
  EXPECT_EQ(model.state(), BusState::bus_off);
  EXPECT_EQ(model.last_bus_off_ns(), 30);
  EXPECT_EQ(model.tx_error_counter(), 255);
  EXPECT_EQ(model.rx_error_counter(), 12);
  f.t_ns = 40;
  f.id = CAN_ERR_RESTARTED;
  model.on_frame(f);
  EXPECT_EQ(model.state(), BusState::error_active);
  EXPECT_EQ(model.last_change_ns(), 40);
  EXPECT_EQ(model.counters().bus_off_events, 1u);
  EXPECT_EQ(model.counters().restarts, 1u);
  EXPECT_EQ(model.counters().state_changes, 4u);
  EXPECT_EQ(model.counters().error_frames, 4u);
  Frame data;
  EXPECT_FALSE(model.on_frame(data));  // data frames do not count
  EXPECT_EQ(model.counters().error_frames, 4u);
}

// Review fixes of issue 15 that the socketpair seam can show (the rest: docs/can.md).

TEST(ReceiveLoop, HangupOfOneBusIsSeenWhileAnotherDeliversFrames) {
  // EPOLLHUP used the whole batch's count: bus 0's frames hid bus 1's hang-up.
  Pair bus0;
  auto* bus1 = new Pair;
  auto reader = SocketCanReader::adopt({bus0.reader, bus1->reader}, {});
  delete bus1;
  Frame frames[8];
  PollStatus status;
  for (int tries = 0; tries < 5 && reader->health(1).link == LinkState::up; ++tries) {
    bus0.send(classic(0x100, {1}));
    reader->poll(frames, 8, 50, status);
  }
  EXPECT_EQ(reader->health(1).link, LinkState::gone);
  EXPECT_EQ(reader->health(0).link, LinkState::up);
}

TEST(ReceiveLoop, AdoptClosesEverySocketWhenItThrowsPartWay) {
  Pair a, b, c;
  const int closed = dup(b.reader);
  close(closed);  // a descriptor number that is not open
  const int third = c.reader;
  c.reader = -1;  // adopt owns it now
  EXPECT_THROW(SocketCanReader::adopt({a.reader, closed, third}, {}), SocketCanError);
  a.reader = -1;  // closed by the reader's destructor
  EXPECT_LT(fcntl(third, F_GETFD), 0);  // not leaked
  EXPECT_EQ(errno, EBADF);
}

TEST(ReceiveLoop, FramesWithoutKernelStampUseTheSoftwareStampsClock) {
  Frame f;
  ReceiveMeta none;
  timespec before{}, after{};
  clock_gettime(CLOCK_REALTIME, &before);
  BusClock hardware_preferred(TimestampMode::prefer_hardware);
  EXPECT_FALSE(hardware_preferred.stamp(none, f));
  clock_gettime(CLOCK_REALTIME, &after);
  EXPECT_EQ(f.clock, ClockDomain::realtime);
  EXPECT_GE(f.t_ns, before.tv_sec * 1000000000LL + before.tv_nsec);
  EXPECT_LE(f.t_ns, after.tv_sec * 1000000000LL + after.tv_nsec);
  BusClock monotonic(TimestampMode::none);
  monotonic.stamp(none, f);
  EXPECT_EQ(f.clock, ClockDomain::monotonic);  // TimestampMode::none
}

ReceiveMeta stamps(std::int64_t software_ns, std::int64_t hardware_ns) {
  ReceiveMeta m;
  m.has_software_stamp = software_ns != 0, m.software_ns = software_ns;
  m.has_hardware_stamp = hardware_ns != 0, m.hardware_ns = hardware_ns;
  return m;
}

TEST(BusClock, AHardwareStampedBusStaysOnTheHardwareClock) {
  // prefer_hardware used to take each frame's best stamp: a frame without a hardware stamp
  // dropped into CLOCK_REALTIME in the middle of a raw-hardware-clock bus.
  BusClock clock(TimestampMode::prefer_hardware);
  Frame f;
  EXPECT_FALSE(clock.stamp(stamps(5000, 1000), f));
  EXPECT_EQ(f.t_ns, 1000);
  EXPECT_EQ(f.clock, ClockDomain::hardware);
  EXPECT_EQ(clock.domain(), ClockDomain::hardware);
  // No hardware stamp: the software stamp moved by the last hardware − software offset.
  EXPECT_TRUE(clock.stamp(stamps(6000, 0), f));
  EXPECT_EQ(f.t_ns, 6000 + (1000 - 5000));
  EXPECT_EQ(f.clock, ClockDomain::hardware);
  EXPECT_FALSE(clock.stamp(stamps(7000, 3100), f));  // the offset follows the clocks' drift
  EXPECT_TRUE(clock.stamp(stamps(8000, 0), f));
  EXPECT_EQ(f.t_ns, 8000 + (3100 - 7000));
  EXPECT_EQ(f.clock, ClockDomain::hardware);
}

TEST(BusClock, ABusWhoseFirstFrameHasNoHardwareStampStaysOnTheSoftwareClock) {
  BusClock clock(TimestampMode::prefer_hardware);
  Frame f;
  clock.stamp(stamps(5000, 0), f);
  EXPECT_EQ(f.clock, ClockDomain::kernel_software);
  EXPECT_EQ(clock.domain(), ClockDomain::kernel_software);
  EXPECT_FALSE(clock.stamp(stamps(6000, 1000), f));  // a hardware stamp that appears later is ignored
  EXPECT_EQ(f.t_ns, 6000);
  EXPECT_EQ(f.clock, ClockDomain::kernel_software);
  BusClock software(TimestampMode::software);
  software.stamp(stamps(5000, 1000), f);
  EXPECT_EQ(f.t_ns, 5000);
  EXPECT_EQ(f.clock, ClockDomain::kernel_software);
}

TEST(ReceiveLoop, ASoftwareStampedBusKeepsCLOCK_REALTIMEWhenStampsStop) {
  // Through the seam: AF_UNIX gives SO_TIMESTAMPNS software stamps (never SO_TIMESTAMPING
  // nor hardware stamps, see docs/can.md), so a bus whose stamps stop stays on CLOCK_REALTIME.
  Pair bus;
  const int on = 1, off = 0;
  ASSERT_EQ(setsockopt(bus.reader, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on), 0);
  auto reader = SocketCanReader::adopt({bus.reader}, {});
  Frame frames[4];
  PollStatus status;
  timespec before{}, after{};
  clock_gettime(CLOCK_REALTIME, &before);
  bus.send(classic(0x100, {1}));
  ASSERT_EQ(reader->poll(frames, 4, 500, status), 1u);
  EXPECT_EQ(frames[0].clock, ClockDomain::kernel_software);
  ASSERT_EQ(setsockopt(bus.reader, SOL_SOCKET, SO_TIMESTAMPNS, &off, sizeof off), 0);
  bus.send(classic(0x100, {2}));
  ASSERT_EQ(reader->poll(frames + 1, 3, 500, status), 1u);
  clock_gettime(CLOCK_REALTIME, &after);
  EXPECT_EQ(frames[1].clock, ClockDomain::realtime);
  for (int k = 0; k < 2; ++k) {
    EXPECT_GE(frames[k].t_ns, before.tv_sec * 1000000000LL + before.tv_nsec) << k;
    EXPECT_LE(frames[k].t_ns, after.tv_sec * 1000000000LL + after.tv_nsec) << k;
  }
  EXPECT_LE(frames[0].t_ns, frames[1].t_ns);
  EXPECT_EQ(reader->health(0).estimated_stamps, 0u);
}

TEST(ReceiveLoop, APollOverTwoBusesIsInTimeOrder) {
  // drain() takes one bus after another: bus 0's frames at t1 and t3 came before bus 1's at
  // t2. AF_UNIX stamps a datagram when it is sent (SO_TIMESTAMPNS), so the seam shows it.
  Pair bus0, bus1;
  const int on = 1;
  ASSERT_EQ(setsockopt(bus0.reader, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on), 0);
  ASSERT_EQ(setsockopt(bus1.reader, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on), 0);
  auto reader = SocketCanReader::adopt({bus0.reader, bus1.reader}, {});
  const timespec pause{0, 200000};
  bus0.send(classic(0x001, {}));
  nanosleep(&pause, nullptr);
  bus1.send(classic(0x002, {}));
  nanosleep(&pause, nullptr);
  bus0.send(classic(0x003, {}));
  Frame frames[8];
  PollStatus status;
  const std::size_t n = reader->poll(frames, 8, 100, status);  // both buses are ready: one poll
  ASSERT_EQ(n, 3u);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(frames[k].clock, ClockDomain::kernel_software);
    EXPECT_EQ(frames[k].id, k + 1) << "bus " << int(frames[k].bus);
  }
}

TEST(ReceiveLoop, CanFdFramesArriveOnlyOnBusesWithFd) {
  Pair fd_bus, classic_bus;
  SocketCanOptions options;
  options.fd = {true};  // bus 1: missing = classic only
  auto reader = SocketCanReader::adopt({fd_bus.reader, classic_bus.reader}, options);
  canfd_frame fd{};
  fd.can_id = 0x123;
  fd.len = 12;
  fd.data[11] = 0x5A;
  fd_bus.send(fd);
  classic_bus.send(fd);
  classic_bus.send(classic(0x124, {7}));
  Frame frames[8];
  PollStatus status;
  std::size_t n = 0;
  for (int tries = 0; tries < 10 && n < 2; ++tries) n += reader->poll(frames + n, 8 - n, 100, status);
  ASSERT_EQ(n, 2u);
  EXPECT_EQ(reader->poll(frames + n, 8 - n, 50, status), 0u);
  int fd_seen = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (frames[k].fd) {
      ++fd_seen;
      EXPECT_EQ(frames[k].bus, 0);
      EXPECT_EQ(frames[k].data[11], 0x5A);
    } else {
      EXPECT_EQ(frames[k].bus, 1);
      EXPECT_EQ(frames[k].id, 0x124u);
    }
  }
  EXPECT_EQ(fd_seen, 1);
}

TEST(ReceiveLoop, BatchesAreMergedByTimeStamp) {
  Frame frames[6];
  const std::int64_t t[6] = {10, 30, 50, 20, 40, 40};  // bus 0 drained, then bus 1
  for (int k = 0; k < 6; ++k) frames[k].t_ns = t[k], frames[k].bus = k < 3 ? 0 : 1, frames[k].id = static_cast<std::uint32_t>(k);
  sort_by_time(frames, 6);
  const std::uint32_t want[6] = {0, 3, 1, 4, 5, 2};  // equal stamps keep their order
  for (int k = 0; k < 6; ++k) EXPECT_EQ(frames[k].id, want[k]) << k;
}

TEST(BusState, RestartOutsideTheErrorProtocolClearsBusOff) {
  BusStateModel m;
  Frame off;
  off.kind = FrameKind::error;
  off.id = error_class::bus_off;
  off.t_ns = 100;
  m.on_frame(off);
  ASSERT_EQ(m.state(), BusState::bus_off);
  m.restart(200);  // what the reader does when a downed link comes back up
  EXPECT_EQ(m.state(), BusState::error_active);
  EXPECT_EQ(m.last_change_ns(), 200);
  EXPECT_EQ(m.last_bus_off_ns(), 100);
}
