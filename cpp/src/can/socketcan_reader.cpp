// SocketCAN receive loop: epoll over raw CAN sockets, recvmmsg batches, control-message
// parsing, link-loss handling and rebinding. All buffers are sized at construction.
#include "tyrefric/can/socketcan_reader.hpp"

#include <algorithm>

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/net_tstamp.h>
#include <net/if.h>
#include <sys/epoll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tyrefric::can {
namespace {

// On 64-bit Linux the *_OLD and *_NEW control messages have the same layout; both are
// accepted so a y2038-safe libc (which asks for *_NEW) works too.
#ifndef SO_TIMESTAMPING_OLD
#define SO_TIMESTAMPING_OLD 37
#endif
#ifndef SO_TIMESTAMPING_NEW
#define SO_TIMESTAMPING_NEW 65
#endif
#ifndef SO_TIMESTAMPNS_OLD
#define SO_TIMESTAMPNS_OLD 35
#endif
#ifndef SO_TIMESTAMPNS_NEW
#define SO_TIMESTAMPNS_NEW 64
#endif
#ifndef SO_TIMESTAMP_OLD
#define SO_TIMESTAMP_OLD 29
#endif
#ifndef SO_TIMESTAMP_NEW
#define SO_TIMESTAMP_NEW 63
#endif

struct Timespec64 {
  std::int64_t sec;
  std::int64_t nsec;
};
static_assert(sizeof(Timespec64) == 16, "kernel timespec layout");

std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::int64_t to_ns(const Timespec64& t) noexcept { return t.sec * 1000000000 + t.nsec; }

constexpr std::size_t kDatagramBytes = 80;   // > CANFD_MTU, so a larger datagram shows as MSG_TRUNC
constexpr std::size_t kControlBytes = 256;
constexpr int kMaxEvents = 16;

}  // namespace

SocketCanErrorKind classify_errno(int err) noexcept {
  switch (err) {
    case EAFNOSUPPORT: return SocketCanErrorKind::no_pf_can;
    case ENODEV: return SocketCanErrorKind::interface_missing;
    case ENETDOWN: return SocketCanErrorKind::interface_down;
    case EPERM:
    case EACCES: return SocketCanErrorKind::permission_denied;
    default: return SocketCanErrorKind::system;
  }
}

namespace {

std::string describe(SocketCanErrorKind kind, const std::string& name, int err, const char* call) {
  switch (kind) {
    case SocketCanErrorKind::no_pf_can:
      return "CAN interface '" + name + "': this kernel has no PF_CAN socket support (" + call +
             " failed with EAFNOSUPPORT); load the can and can_raw modules or use a log file";
    case SocketCanErrorKind::interface_missing:
      return "CAN interface '" + name + "': no such interface";
    case SocketCanErrorKind::interface_down:
      return "CAN interface '" + name + "': interface is down (bring it up: ip link set " + name +
             " up type can bitrate ...)";
    case SocketCanErrorKind::permission_denied:
      return "CAN interface '" + name + "': permission denied (" + call + ": " + std::strerror(err) + ")";
    default:
      return "CAN interface '" + name + "': " + call + " failed: " + std::strerror(err);
  }
}

// Opens, configures and binds one raw CAN socket; returns fd or -1 with err/call set.
// No allocation, no exceptions (also used for rebinding from poll()).
int open_can_socket(const std::string& name, const SocketCanOptions& o, const std::vector<IdFilter>* filters,
                    bool fd_frames, unsigned& ifindex, int& rcvbuf, bool& forced, int& err, const char*& call) noexcept {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    err = errno, call = "socket(PF_CAN, SOCK_RAW, CAN_RAW)";
    return -1;
  }
  auto fail = [&](const char* what, int e) {
    err = e, call = what;
    close(fd);
    return -1;
  };
  ifindex = if_nametoindex(name.c_str());
  if (ifindex == 0) return fail("if_nametoindex", ENODEV);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) < 0) return fail("ioctl(SIOCGIFFLAGS)", errno);
  if (!(ifr.ifr_flags & IFF_UP)) return fail("SIOCGIFFLAGS", ENETDOWN);
  if (filters && !filters->empty()) {
    can_filter table[512];
    const std::size_t n = filters->size() < 512 ? filters->size() : 512;
    for (std::size_t k = 0; k < n; ++k) {
      const IdFilter& f = (*filters)[k];
      // Match the exact id and its format; RTR frames of the id are let through too.
      table[k].can_id = f.extended ? (f.id | CAN_EFF_FLAG) : f.id;
      table[k].can_mask = (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG;
    }
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, table, static_cast<socklen_t>(n * sizeof(can_filter))) < 0)
      return fail("setsockopt(CAN_RAW_FILTER)", errno);
  }
  if (o.error_frames) {
    const can_err_mask_t mask = CAN_ERR_MASK;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0)
      return fail("setsockopt(CAN_RAW_ERR_FILTER)", errno);
  }
  if (fd_frames) {
    const int on = 1;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0)
      return fail("setsockopt(CAN_RAW_FD_FRAMES)", errno);
  }
  // SO_RCVBUFFORCE needs CAP_NET_ADMIN; without it SO_RCVBUF (capped by rmem_max).
  forced = setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &o.receive_buffer_bytes, sizeof(int)) == 0;
  if (!forced && setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &o.receive_buffer_bytes, sizeof(int)) < 0)
    return fail("setsockopt(SO_RCVBUF)", errno);
  socklen_t len = sizeof rcvbuf;
  getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, &len);
  const int on = 1;
  if (setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) return fail("setsockopt(SO_RXQ_OVFL)", errno);
  if (o.timestamps != TimestampMode::none) {
    int flags = SOF_TIMESTAMPING_RX_SOFTWARE | SOF_TIMESTAMPING_SOFTWARE;
    if (o.timestamps == TimestampMode::prefer_hardware) flags |= SOF_TIMESTAMPING_RX_HARDWARE | SOF_TIMESTAMPING_RAW_HARDWARE;
    if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPING, &flags, sizeof flags) < 0) {
      // Old kernels: nanosecond software stamps only.
      if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) return fail("setsockopt(SO_TIMESTAMPNS)", errno);
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(ifindex);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail("bind", errno);
  return fd;
}

}  // namespace

const char* to_string(SocketCanErrorKind kind) noexcept {
  switch (kind) {
    case SocketCanErrorKind::no_pf_can: return "no_pf_can";
    case SocketCanErrorKind::interface_missing: return "interface_missing";
    case SocketCanErrorKind::interface_down: return "interface_down";
    case SocketCanErrorKind::permission_denied: return "permission_denied";
    case SocketCanErrorKind::invalid_option: return "invalid_option";
    case SocketCanErrorKind::system: return "system";
  }
  return "unknown";
}

SocketCanError::SocketCanError(SocketCanErrorKind kind, std::string interface, int error_number,
                               const std::string& message)
    : std::runtime_error(message), kind_(kind), interface_(std::move(interface)), errno_(error_number) {}

ReceiveMeta parse_control_messages(const msghdr& message) noexcept {
  ReceiveMeta meta;
  if (!message.msg_control || message.msg_controllen < sizeof(cmsghdr)) return meta;
  for (cmsghdr* c = CMSG_FIRSTHDR(const_cast<msghdr*>(&message)); c; c = CMSG_NXTHDR(const_cast<msghdr*>(&message), c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    const unsigned char* data = CMSG_DATA(c);
    const std::size_t payload = c->cmsg_len >= CMSG_LEN(0) ? c->cmsg_len - CMSG_LEN(0) : 0;
    switch (c->cmsg_type) {
      case SO_TIMESTAMPING_OLD:
      case SO_TIMESTAMPING_NEW: {
        // ts[0] software, ts[1] legacy (unused), ts[2] raw hardware.
        if (payload < 3 * sizeof(Timespec64)) break;
        Timespec64 ts[3];
        std::memcpy(ts, data, sizeof ts);
        if (ts[0].sec || ts[0].nsec) meta.has_software_stamp = true, meta.software_ns = to_ns(ts[0]);
        if (ts[2].sec || ts[2].nsec) meta.has_hardware_stamp = true, meta.hardware_ns = to_ns(ts[2]);
        break;
      }
      case SO_TIMESTAMPNS_OLD:
      case SO_TIMESTAMPNS_NEW: {
        if (payload < sizeof(Timespec64)) break;
        Timespec64 ts;
        std::memcpy(&ts, data, sizeof ts);
        meta.has_software_stamp = true, meta.software_ns = to_ns(ts);
        break;
      }
      case SO_TIMESTAMP_OLD:
      case SO_TIMESTAMP_NEW: {
        if (payload < sizeof(Timespec64)) break;
        Timespec64 tv;  // {sec, usec}
        std::memcpy(&tv, data, sizeof tv);
        meta.has_software_stamp = true, meta.software_ns = tv.sec * 1000000000 + tv.nsec * 1000;
        break;
      }
      case SO_RXQ_OVFL: {
        if (payload < sizeof(std::uint32_t)) break;
        std::memcpy(&meta.drop_counter, data, sizeof meta.drop_counter);
        meta.has_drop_counter = true;
        break;
      }
      default: break;
    }
  }
  return meta;
}

bool frame_from_datagram(const void* bytes, std::size_t size, Frame& f) noexcept {
  f = Frame{};
  if (size == CAN_MTU) {
    can_frame cf;
    std::memcpy(&cf, bytes, sizeof cf);
    if (cf.len > CAN_MAX_DLEN) return false;
    f.length = cf.len;
    if (cf.len == CAN_MAX_DLEN && cf.len8_dlc > CAN_MAX_DLEN && cf.len8_dlc <= CAN_MAX_RAW_DLC) f.raw_dlc = cf.len8_dlc;
    std::memcpy(f.data.data(), cf.data, cf.len);
    if (cf.can_id & CAN_ERR_FLAG) {
      f.kind = FrameKind::error;
      f.id = cf.can_id & CAN_ERR_MASK;
    } else {
      f.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
      f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      if (cf.can_id & CAN_RTR_FLAG) f.kind = FrameKind::remote;
    }
    if (f.kind == FrameKind::remote) f.data.fill(0);
    return true;
  }
  if (size == CANFD_MTU) {
    canfd_frame cf;
    std::memcpy(&cf, bytes, sizeof cf);
    if (!is_valid_fd_length(cf.len)) return false;
    if (cf.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) return false;  // no error/remote frames in FD
    f.fd = true;
    f.fd_flags = cf.flags;
    f.length = cf.len;
    f.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
    f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    std::memcpy(f.data.data(), cf.data, cf.len);
    return true;
  }
  return false;
}

bool BusClock::stamp(const ReceiveMeta& meta, Frame& f) noexcept {
  if (mode_ == TimestampMode::none) {
    f.t_ns = monotonic_ns(), f.clock = ClockDomain::monotonic;
    return false;
  }
  if (mode_ == TimestampMode::prefer_hardware && domain_ == ClockDomain::none) {
    domain_ = meta.has_hardware_stamp ? ClockDomain::hardware : ClockDomain::kernel_software;
  }
  // The software stamp, else now on the same clock (CLOCK_REALTIME).
  const std::int64_t software = meta.has_software_stamp ? meta.software_ns : realtime_ns();
  if (mode_ == TimestampMode::prefer_hardware && domain_ == ClockDomain::hardware) {
    f.clock = ClockDomain::hardware;
    if (meta.has_hardware_stamp) {
      f.t_ns = meta.hardware_ns;
      hardware_minus_software_ns_ = meta.hardware_ns - software;
      return false;
    }
    f.t_ns = software + hardware_minus_software_ns_;
    return true;
  }
  f.t_ns = software;
  f.clock = meta.has_software_stamp ? ClockDomain::kernel_software : ClockDomain::realtime;
  return false;
}

void sort_by_time(Frame* frames, std::size_t n) noexcept {
  for (std::size_t i = 1; i < n; ++i) {
    if (frames[i].t_ns >= frames[i - 1].t_ns) continue;
    Frame moving = frames[i];
    std::size_t j = i;
    while (j > 0 && frames[j - 1].t_ns > moving.t_ns) {
      frames[j] = frames[j - 1];
      --j;
    }
    frames[j] = moving;
  }
}

struct SocketCanReader::Buffers {
  std::vector<mmsghdr> messages;
  std::vector<iovec> iov;
  std::vector<unsigned char> datagrams;
  std::vector<unsigned char> control;
  epoll_event events[kMaxEvents];
};

SocketCanReader::SocketCanReader(SocketCanOptions options, bool adopted) : options_(std::move(options)) {
  if (options_.batch == 0 || options_.batch > 1024) {
    throw SocketCanError(SocketCanErrorKind::invalid_option, "", 0,
                         "socketcan.batch: expected 1..1024, got " + std::to_string(options_.batch));
  }
  if (!adopted && options_.interfaces.empty()) {
    throw SocketCanError(SocketCanErrorKind::invalid_option, "", 0, "socketcan.interfaces: expected at least one interface");
  }
  if (options_.interfaces.size() > 255) {
    throw SocketCanError(SocketCanErrorKind::invalid_option, "", 0, "socketcan.interfaces: at most 255 buses");
  }
  for (const auto& name : options_.interfaces) {
    if (name.empty() || name.size() >= IFNAMSIZ) {
      throw SocketCanError(SocketCanErrorKind::invalid_option, name, 0,
                           "CAN interface '" + name + "': expected a name of 1.." + std::to_string(IFNAMSIZ - 1) + " characters");
    }
  }
  buffers_ = new Buffers;
  const unsigned b = options_.batch;
  buffers_->messages.resize(b);
  buffers_->iov.resize(b);
  buffers_->datagrams.resize(b * kDatagramBytes);
  buffers_->control.resize(b * kControlBytes);
  for (unsigned k = 0; k < b; ++k) {
    buffers_->iov[k].iov_base = buffers_->datagrams.data() + k * kDatagramBytes;
    buffers_->iov[k].iov_len = kDatagramBytes;
  }
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  if (epoll_fd_ < 0) {
    const int e = errno;
    delete buffers_;
    throw SocketCanError(SocketCanErrorKind::system, "", e, std::string("epoll_create1 failed: ") + std::strerror(e));
  }
}

SocketCanReader::SocketCanReader(SocketCanOptions options) : SocketCanReader(std::move(options), false) {
  // The delegated constructor has finished, so if open_bus throws the destructor closes
  // whatever was opened so far.
  buses_.resize(options_.interfaces.size());
  for (std::size_t i = 0; i < buses_.size(); ++i) {
    buses_[i].name = options_.interfaces[i];
    buses_[i].clock = BusClock(options_.timestamps);
  }
  for (std::size_t i = 0; i < buses_.size(); ++i) open_bus(i);
}

std::unique_ptr<SocketCanReader> SocketCanReader::adopt(std::vector<int> sockets, SocketCanOptions options) {
  options.interfaces.clear();
  std::unique_ptr<SocketCanReader> owner(new SocketCanReader(std::move(options), true));
  SocketCanReader& reader = *owner;
  reader.buses_.resize(sockets.size());
  std::size_t owned = 0;  // sockets[0..owned) belong to buses (the destructor closes them)
  try {
  for (std::size_t i = 0; i < sockets.size(); ++i) {
    Bus& bus = reader.buses_[i];
    bus.name = "adopted" + std::to_string(i);
    bus.adopted = true;
    bus.clock = BusClock(reader.options_.timestamps);
    if (fcntl(sockets[i], F_GETFD) < 0) {
      throw SocketCanError(SocketCanErrorKind::invalid_option, bus.name, errno,
                           "adopted socket " + std::to_string(i) + ": fd " + std::to_string(sockets[i]) + " is not open");
    }
    fcntl(sockets[i], F_SETFL, fcntl(sockets[i], F_GETFL) | O_NONBLOCK);
    bus.fd = sockets[i];
    owned = i + 1;
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u32 = static_cast<std::uint32_t>(i);
    if (epoll_ctl(reader.epoll_fd_, EPOLL_CTL_ADD, bus.fd, &ev) < 0) {
      throw SocketCanError(SocketCanErrorKind::system, bus.name, errno, "epoll_ctl(ADD) failed on an adopted socket");
    }
  }
  } catch (...) {
    // The reader took ownership of every socket: close the ones no bus holds yet.
    for (std::size_t k = owned; k < sockets.size(); ++k) {
      if (sockets[k] >= 0 && fcntl(sockets[k], F_GETFD) >= 0) close(sockets[k]);
    }
    throw;
  }
  return owner;
}

SocketCanReader::~SocketCanReader() {
  for (auto& bus : buses_) {
    if (bus.fd >= 0) close(bus.fd);
  }
  if (epoll_fd_ >= 0) close(epoll_fd_);
  delete buffers_;
}

void SocketCanReader::open_bus(std::size_t i) {
  Bus& bus = buses_[i];
  int err = 0;
  const char* call = "";
  const auto* filters = i < options_.filters.size() ? &options_.filters[i] : nullptr;
  if (filters && filters->size() > 512) {
    throw SocketCanError(SocketCanErrorKind::invalid_option, bus.name, 0,
                         "CAN interface '" + bus.name + "': at most 512 receive filters, got " + std::to_string(filters->size()));
  }
  bus.fd = open_can_socket(bus.name, options_, filters, fd_frames(i), bus.ifindex, bus.rcvbuf, bus.rcvbuf_forced, err, call);
  if (bus.fd < 0) {
    const auto kind = classify_errno(err);
    throw SocketCanError(kind, bus.name, err, describe(kind, bus.name, err, call));
  }
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u32 = static_cast<std::uint32_t>(i);
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, bus.fd, &ev) < 0) {
    err = errno;
    throw SocketCanError(SocketCanErrorKind::system, bus.name, err, describe(SocketCanErrorKind::system, bus.name, err, "epoll_ctl"));
  }
}

void SocketCanReader::lose(std::size_t i, int err) noexcept {
  Bus& bus = buses_[i];
  const LinkState next = (err == ENETDOWN) ? LinkState::down : LinkState::gone;
  if (bus.health.link == LinkState::up) ++bus.health.link_losses;
  bus.health.link = next;
  bus.health.last_errno = err;
  if (next == LinkState::gone && bus.fd >= 0) {
    epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, bus.fd, nullptr);
    close(bus.fd);
    bus.fd = -1;
  }
  bus.next_rebind_ns = monotonic_ns() + static_cast<std::int64_t>(options_.rebind_interval_ms) * 1000000;
}

bool SocketCanReader::try_reopen(std::size_t i) noexcept {
  Bus& bus = buses_[i];
  if (bus.adopted) return false;
  bus.next_rebind_ns = monotonic_ns() + static_cast<std::int64_t>(options_.rebind_interval_ms) * 1000000;
  if (bus.health.link == LinkState::down && bus.fd >= 0) {
    // Still bound: frames flow again once the link is up.
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, bus.name.c_str(), bus.name.size());
    if (ioctl(bus.fd, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP)) {
      // ip link set down/up restarts the controller without CAN_ERR_RESTARTED: a bus-off
      // seen before is over.
      bus.health.link = LinkState::up;
      bus.health.bus_state.restart(realtime_ns());
      ++bus.health.rebinds;
      return true;
    }
    if (if_nametoindex(bus.name.c_str()) == 0) lose(i, ENODEV);
    return false;
  }
  int err = 0;
  const char* call = "";
  const auto* filters = i < options_.filters.size() ? &options_.filters[i] : nullptr;
  const int fd = open_can_socket(bus.name, options_, filters, fd_frames(i), bus.ifindex, bus.rcvbuf, bus.rcvbuf_forced, err, call);
  if (fd < 0) {
    bus.health.last_errno = err;
    return false;
  }
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u32 = static_cast<std::uint32_t>(i);
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) < 0) {
    close(fd);
    return false;
  }
  bus.fd = fd;
  bus.last_drop_counter = 0;  // a new socket counts from zero
  bus.health.link = LinkState::up;
  bus.health.bus_state.restart(realtime_ns());  // a re-created interface starts afresh
  ++bus.health.rebinds;
  return true;
}

std::size_t SocketCanReader::drain(std::size_t i, Frame* frames, std::size_t capacity) noexcept {
  Bus& bus = buses_[i];
  Buffers& b = *buffers_;
  const bool fd_frames_on = fd_frames(i);
  std::size_t n = 0;
  while (n < capacity && bus.fd >= 0) {
    const unsigned want = static_cast<unsigned>(capacity - n < options_.batch ? capacity - n : options_.batch);
    for (unsigned k = 0; k < want; ++k) {
      msghdr& h = b.messages[k].msg_hdr;
      h = msghdr{};
      h.msg_iov = &b.iov[k];
      h.msg_iovlen = 1;
      h.msg_control = b.control.data() + k * kControlBytes;
      h.msg_controllen = kControlBytes;
      b.messages[k].msg_len = 0;
    }
    const int r = recvmmsg(bus.fd, b.messages.data(), want, MSG_DONTWAIT, nullptr);
    if (r < 0) {
      const int e = errno;
      if (e == EAGAIN || e == EWOULDBLOCK) break;
      if (e == EINTR) continue;
      if (e == ENETDOWN || e == ENODEV || e == ENXIO) {
        lose(i, e == ENXIO ? ENODEV : e);
      } else {
        bus.health.last_errno = e;
      }
      break;
    }
    if (r == 0) {
      if (bus.adopted) lose(i, EPIPE);  // peer closed
      break;
    }
    for (int k = 0; k < r; ++k) {
      const msghdr& h = b.messages[k].msg_hdr;
      const ReceiveMeta meta = parse_control_messages(h);
      if (meta.has_drop_counter) {
        // Cumulative per socket; unsigned difference survives wrap-around.
        bus.health.kernel_drops += meta.drop_counter - bus.last_drop_counter;
        bus.last_drop_counter = meta.drop_counter;
      }
      if (bus.adopted && b.messages[k].msg_len == 0) {
        lose(i, EPIPE);
        break;
      }
      Frame& f = frames[n];
      if ((h.msg_flags & MSG_TRUNC) || !frame_from_datagram(b.iov[k].iov_base, b.messages[k].msg_len, f)) {
        ++bus.health.malformed;
        continue;
      }
      if (f.fd && !fd_frames_on) continue;  // an adopted socket: what the kernel would never deliver
      if (bus.clock.stamp(meta, f)) ++bus.health.estimated_stamps;
      f.bus = static_cast<std::uint8_t>(i);
      f.local = (h.msg_flags & MSG_DONTROUTE) != 0;  // CAN_RAW: sent from this host
      if (f.kind == FrameKind::error) {
        ++bus.health.error_frames;
        bus.health.bus_state.on_frame(f);
      } else {
        ++bus.health.frames;
      }
      bus.health.last_frame_ns = f.t_ns;
      ++n;
    }
    if (static_cast<unsigned>(r) < want) break;
  }
  return n;
}

std::size_t SocketCanReader::poll(Frame* frames, std::size_t capacity, int timeout_ms, PollStatus& status) noexcept {
  const std::int64_t now = monotonic_ns();
  for (std::size_t i = 0; i < buses_.size(); ++i) {
    if (buses_[i].health.link != LinkState::up && !buses_[i].adopted && now >= buses_[i].next_rebind_ns) try_reopen(i);
  }
  std::size_t n = 0;
  // A lost interface is retried only here: never sleep past the next retry (with every
  // interface gone the epoll set is empty and an unbounded wait would never return).
  int wait_ms = capacity == 0 ? 0 : timeout_ms;
  for (const auto& bus : buses_) {
    if (bus.health.link == LinkState::up || bus.adopted) continue;
    const std::int64_t until = (bus.next_rebind_ns - now + 999999) / 1000000;
    const int cap = static_cast<int>(std::max<std::int64_t>(0, std::min<std::int64_t>(until, INT32_MAX)));
    if (wait_ms < 0 || cap < wait_ms) wait_ms = cap;
  }
  const int ready = epoll_wait(epoll_fd_, buffers_->events, kMaxEvents, wait_ms);
  if (ready < 0 && errno != EINTR) {
    status = PollStatus::failed;
    return 0;
  }
  for (int e = 0; e < ready && n < capacity; ++e) {
    const std::size_t i = buffers_->events[e].data.u32;
    if (i >= buses_.size()) continue;
    const std::size_t got = drain(i, frames + n, capacity - n);
    n += got;
    if ((buffers_->events[e].events & EPOLLHUP) && buses_[i].adopted && buses_[i].fd >= 0) {
      // Hang-up with nothing left to read on this bus: the peer is gone.
      if (got == 0) lose(i, EPIPE);
    }
  }
  sort_by_time(frames, n);  // buses are drained one after another
  bool all_up = true;
  for (const auto& bus : buses_) all_up = all_up && bus.health.link == LinkState::up;
  status = !all_up ? PollStatus::degraded : (n > 0 ? PollStatus::frames : PollStatus::timeout);
  return n;
}

}  // namespace tyrefric::can
