// tyrefric-ecu: the friction estimator on CAN, live (SocketCAN) or from candump logs.
//
//   tyrefric-ecu --config car.toml --can vehicle=can0,optical=can1,tie_rod=can2 [--tx can3]
//   tyrefric-ecu --config car.toml --replay drive.log [--realtime] [--output out.csv]
//   tyrefric-ecu --config car.toml --replay vehicle=a.log,optical=b.log,tie_rod=c.log
//
// Estimates go to stdout (or --output) as CSV with Estimator.run's columns; with --tx IFACE
// also as CAN frames of the output DBC (and/or --tx-log FILE as a candump log). SIGINT and
// SIGTERM stop the loop; a summary goes to stderr. --output and --tx-log are written to a
// temporary file beside the target and renamed over it when the run ends (a replay's end,
// a live run's SIGINT/SIGTERM), so the target is never a partial file. Everything is set up
// before the loop; the loop itself (poll/read, decode, supervise, estimate, write) allocates
// nothing.
#include <fcntl.h>
#include <sys/stat.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tyrefric/can/candump_log.hpp"
#include "tyrefric/can/dbc.hpp"
#include "tyrefric/can/socketcan_reader.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/pipeline/can_estimator.hpp"
#include "tyrefric/pipeline/candump_replay.hpp"
#include "tyrefric/pipeline/estimate_output.hpp"
#include "tyrefric/pipeline/live_loop.hpp"
#include "tyrefric/pipeline/replay_loop.hpp"

using namespace tyrefric;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A file argument that cannot be used (missing, a directory, an input as output, an
// unusable log): one line, exit 2, nothing written.
struct FileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// --replay LOG: an existing file that is not a directory (FIFOs and devices are fine).
void require_input_file(const std::string& arg, const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw FileError(arg + " '" + path + "': cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw FileError(arg + " '" + path + "': is a directory, expected a candump log");
  if (::access(path.c_str(), R_OK) != 0) throw FileError(arg + " '" + path + "': cannot read: " + std::strerror(errno));
}

// An output must not be one of the inputs: the same device and inode catches the same
// path, a symlink and a hard link alike.
void require_not_input(const std::string& arg, const std::string& out,
                       const std::vector<std::pair<std::string, std::string>>& inputs) {
  struct stat so {};
  if (::stat(out.c_str(), &so) != 0) return;  // does not exist yet: cannot be an input
  if (S_ISDIR(so.st_mode)) throw FileError(arg + " '" + out + "': is a directory, expected a file name");
  for (const auto& [what, in] : inputs) {
    struct stat si {};
    if (::stat(in.c_str(), &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino) {
      throw FileError(arg + " '" + out + "': is the input " + what + " '" + in + "'; refusing to overwrite it");
    }
  }
}

std::string parent_dir(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// An output written beside its target and renamed over it on success, so a failed run
// leaves neither a partial file nor a truncated old one. The mode is what fopen("w")
// would give: an existing file's, else 0666 & ~umask.
class StagedFile {
 public:
  StagedFile(const std::string& arg, const std::string& target) : target_(target) {
    const std::string dir = parent_dir(target);
    struct stat sd {};
    if (::stat(dir.c_str(), &sd) != 0 || !S_ISDIR(sd.st_mode)) {
      throw FileError(arg + " '" + target + "': folder '" + dir + "' does not exist");
    }
    std::string name = target.substr(target.rfind('/') == std::string::npos ? 0 : target.rfind('/') + 1);
    tmp_ = (dir == "." && target.find('/') == std::string::npos ? std::string() : dir + "/") + "." + name + ".XXXXXX";
    const int fd = ::mkstemp(tmp_.data());
    if (fd < 0) throw FileError(arg + " '" + target + "': cannot create a file in '" + dir + "': " + std::strerror(errno));
    struct stat st {};
    mode_t mode;
    if (::stat(target.c_str(), &st) == 0) {
      mode = st.st_mode & 07777;
    } else {
      const mode_t mask = ::umask(0);
      ::umask(mask);
      mode = 0666 & ~mask;
    }
    ::fchmod(fd, mode);
    ::close(fd);
  }
  ~StagedFile() {
    if (!committed_) ::unlink(tmp_.c_str());
  }
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  const std::string& path() const noexcept { return tmp_; }
  void commit() {
    if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
      throw FileError("'" + target_ + "': cannot rename the finished file into place: " + std::strerror(errno));
    }
    committed_ = true;
  }

 private:
  std::string target_, tmp_;
  bool committed_ = false;
};

const char* kUsage =
    "usage: tyrefric-ecu --config FILE (--can BUS=IFACE[,BUS=IFACE...] | --replay LOG | --replay BUS=LOG[,...])\n"
    "                    [--realtime] [--output FILE] [--tx IFACE] [--tx-log FILE] [--dbc-dir DIR]\n"
    "  --config FILE    TOML configuration with a [can] section (e.g. share/tyrefric/golf_mk5_variant.toml)\n"
    "  --can LIST       live SocketCAN: configured bus name = interface; buses not listed use [can.buses.*].interface\n"
    "  --replay LOG     a candump log with every bus, or BUS=LOG,... one log per bus\n"
    "  --realtime       replay at the log's pace instead of full speed\n"
    "  --output FILE    write the CSV there instead of stdout\n"
    "  --tx IFACE       also send Estimate_FL/Estimate_FR (estimator_output.dbc) on this interface\n"
    "  --tx-log FILE    also write those frames as a candump log\n"
    "  --dbc-dir DIR    where relative DBC names of the config resolve (default: next to the config, else installed)\n";

struct Options {
  std::string config;
  std::vector<std::pair<std::string, std::string>> can;  // bus name → interface
  std::string replay;                                      // a single log
  std::vector<std::pair<std::string, std::string>> replay_by_bus;
  bool realtime = false;
  std::string output;
  std::string tx;
  std::string tx_log;
  std::string dbc_dir;
};

std::vector<std::pair<std::string, std::string>> pairs(const std::string& arg, const std::string& value) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t start = 0;
  while (start <= value.size()) {
    const std::size_t comma = value.find(',', start);
    const std::string item = value.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw UsageError(arg + " '" + value + "': expected NAME=VALUE items separated by commas, got '" + item + "'");
    }
    for (const auto& p : out) {
      if (p.first == item.substr(0, eq)) throw UsageError(arg + " '" + value + "': bus '" + p.first + "' given twice");
    }
    out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc || (argv[i + 1][0] == '-' && argv[i + 1][1] == '-')) throw UsageError(a + ": expected a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (a == "--config") {
      o.config = value();
    } else if (a == "--can") {
      o.can = pairs(a, value());
    } else if (a == "--replay") {
      const std::string v = value();
      if (v.find('=') != std::string::npos) o.replay_by_bus = pairs(a, v);
      else o.replay = v;
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--output" || a == "-o") {
      o.output = value();
    } else if (a == "--tx") {
      o.tx = value();
    } else if (a == "--tx-log") {
      o.tx_log = value();
    } else if (a == "--dbc-dir") {
      o.dbc_dir = value();
    } else {
      throw UsageError("unknown argument '" + a + "'");
    }
  }
  if (o.config.empty()) throw UsageError("--config: required");
  const bool live = !o.can.empty();
  const bool replay = !o.replay.empty() || !o.replay_by_bus.empty();
  if (live == replay) throw UsageError("expected exactly one of --can and --replay");
  if (o.realtime && !replay) throw UsageError("--realtime: only with --replay");
  return o;
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// A raw CAN socket for sending (estimates, NMT/SYNC). Errors classified like the reader's.
class CanTransmitter {
 public:
  explicit CanTransmitter(const std::string& iface) : iface_(iface) {
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) fail("socket(PF_CAN, SOCK_RAW, CAN_RAW)");
    if (iface.size() >= IFNAMSIZ) {
      ::close(fd_);
      throw can::SocketCanError(can::SocketCanErrorKind::invalid_option, iface, EINVAL,
                                "--tx '" + iface + "': interface name longer than " + std::to_string(IFNAMSIZ - 1));
    }
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, iface.c_str(), iface.size());
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) fail("ioctl(SIOCGIFINDEX)");
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) fail("bind");
  }
  ~CanTransmitter() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool send(const can::Frame& f) noexcept {
    can_frame raw{};
    raw.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u);
    raw.can_dlc = f.length;
    std::memcpy(raw.data, f.data.data(), f.length > 8 ? 8 : f.length);
    if (::write(fd_, &raw, sizeof(raw)) != static_cast<ssize_t>(sizeof(raw))) {
      ++failures_;
      return false;
    }
    ++sent_;
    return true;
  }
  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t failures() const noexcept { return failures_; }
  const std::string& interface() const noexcept { return iface_; }

 private:
  [[noreturn]] void fail(const std::string& call) {
    const int err = errno;
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    const auto kind = can::classify_errno(err);
    std::string why = kind == can::SocketCanErrorKind::no_pf_can
                          ? "this kernel has no PF_CAN socket support (" + call +
                                " failed with EAFNOSUPPORT); load the can and can_raw modules or use --tx-log"
                          : call + " failed: " + std::strerror(err);
    throw can::SocketCanError(kind, iface_, err, "CAN interface '" + iface_ + "' (--tx): " + why);
  }
  std::string iface_;
  int fd_ = -1;
  std::uint64_t sent_ = 0, failures_ = 0;
};

void print_summary(const pipeline::PipelineConfig& cfg, const pipeline::CanEstimatorPipeline& p,
                   const pipeline::CandumpReplay* replay,
                   const CanTransmitter* tx, std::uint64_t tx_log_frames, bool interrupted) {
  const auto& c = p.counters();
  const auto& s = p.supervisor().counters();
  std::FILE* e = stderr;
  std::fprintf(e, "tyrefric-ecu: %s\n", interrupted ? "stopped by signal" : "end of input");
  std::fprintf(e, "  frames: %llu", static_cast<unsigned long long>(c.frames));
  for (std::size_t b = 0; b < p.bus_count(); ++b) {
    std::fprintf(e, ", %s %llu", cfg.can->buses[b].name.c_str(), static_cast<unsigned long long>(c.frames_per_bus[b]));
  }
  std::fprintf(e, ", unknown bus %llu, our own (local) %llu\n", static_cast<unsigned long long>(c.unknown_bus_frames),
               static_cast<unsigned long long>(s.local_frames));
  std::fprintf(e, "  decode errors: %llu, unknown ids: %llu, counter gaps: %llu, checksum failures: %llu, time reversals: %llu\n",
               static_cast<unsigned long long>(s.decode_errors), static_cast<unsigned long long>(s.unknown_ids),
               static_cast<unsigned long long>(s.counter_gaps), static_cast<unsigned long long>(s.checksum_failures),
               static_cast<unsigned long long>(s.time_reversals));
  std::fprintf(e, "  drops:");
  for (std::size_t b = 0; b < p.bus_count(); ++b) {
    std::fprintf(e, "%s %s %llu", b ? "," : "", cfg.can->buses[b].name.c_str(),
                 static_cast<unsigned long long>(c.drops_per_bus[b]));
  }
  if (replay) {
    std::fprintf(e, "; bad log lines: %llu, unknown interfaces: %llu",
                 static_cast<unsigned long long>(replay->stats().bad_lines),
                 static_cast<unsigned long long>(replay->stats().unknown_interface));
  }
  std::fprintf(e, "\n  bus-state changes:");
  for (std::size_t b = 0; b < p.bus_count(); ++b) {
    std::fprintf(e, "%s %s %llu (now %s)", b ? "," : "", cfg.can->buses[b].name.c_str(),
                 static_cast<unsigned long long>(p.bus_state_changes(b)),
                 can::to_string(p.supervisor().bus_state(b).state()));
  }
  std::fprintf(e, "\n  estimates: %llu at %.6g Hz, stale samples: %llu, stale periods: %llu",
               static_cast<unsigned long long>(c.estimates), 1e9 / static_cast<double>(p.period_ns()),
               static_cast<unsigned long long>(c.stale_samples), static_cast<unsigned long long>(c.stale_periods));
  for (std::size_t i = 1; i < estimator::kSignalCount; ++i) {
    if (c.stale_onsets[i]) {
      std::fprintf(e, ", %s %llu", estimator::to_string(static_cast<estimator::Signal>(i)),
                   static_cast<unsigned long long>(c.stale_onsets[i]));
    }
  }
  std::fprintf(e, "\n  late frames: %llu, time jumps: %llu\n", static_cast<unsigned long long>(c.late_frames),
               static_cast<unsigned long long>(c.time_jumps));
  if (tx) {
    std::fprintf(e, "  tx on %s: %llu frames, %llu failed\n", tx->interface().c_str(),
                 static_cast<unsigned long long>(tx->sent()), static_cast<unsigned long long>(tx->failures()));
  }
  if (tx_log_frames) std::fprintf(e, "  tx log: %llu frames\n", static_cast<unsigned long long>(tx_log_frames));
  if (replay) {
    for (const auto& line : replay->error_lines()) std::fprintf(e, "  bad line %s\n", line.c_str());
  }
}

// "no frame of the log is on a configured bus", with what the log holds and what the
// configuration expects, so a wrong interface name is obvious.
std::string unusable_log_message(const std::vector<pipeline::ReplayLog>& logs, const pipeline::CandumpReplay& replay,
                                 const can::CanConfig& cc) {
  std::string files;
  for (const auto& l : logs) files += (files.empty() ? "'" : ", '") + l.path + "'";
  std::string found;
  for (const auto& n : replay.interfaces_seen()) found += (found.empty() ? "" : ", ") + n;
  std::string configured;
  for (const auto& b : cc.buses) {
    configured += (configured.empty() ? "" : ", ") + b.name + (b.interface.empty() ? "" : " (" + b.interface + ")");
  }
  const auto& st = replay.stats();
  std::string what;
  if (st.frames == 0) {
    what = replay.lines() == 0 ? "the log is empty" : "no frame could be read (" + std::to_string(st.bad_lines) +
                                                         " bad lines: not a candump log?)";
  } else {
    what = "no frame is on a configured bus (" + std::to_string(st.frames) + " frames on interfaces " + found + ")";
  }
  return "--replay " + files + ": " + what + "; configured buses: " + configured;
}

int run(const Options& o) {
  require_input_file("--config", o.config);
  const pipeline::PipelineConfig cfg = pipeline::load_config(o.config, o.dbc_dir);
  if (!cfg.can) throw UsageError("--config '" + o.config + "': the file has no [can] section");
  pipeline::CanEstimatorPipeline pipe(cfg);
  const can::CanConfig& cc = *cfg.can;
  const bool replaying = o.can.empty();

  // Every input, so that no output can be one of them.
  std::vector<std::pair<std::string, std::string>> inputs{{"--config", o.config}};
  std::vector<pipeline::ReplayLog> logs;
  if (replaying) {
    logs = o.replay.empty() ? pipeline::logs_by_bus_name(cc, o.replay_by_bus)
                            : std::vector<pipeline::ReplayLog>{pipeline::ReplayLog{o.replay, -1}};
    for (const auto& l : logs) {
      require_input_file("--replay", l.path);
      inputs.emplace_back("--replay", l.path);
    }
  }
  for (const auto& b : cc.buses) {
    for (const auto& d : b.dbc_paths) inputs.emplace_back("DBC", d);
  }
  if (!o.output.empty()) require_not_input("--output", o.output, inputs);
  if (!o.tx_log.empty()) {
    require_not_input("--tx-log", o.tx_log, inputs);
    require_not_input("--tx-log", o.tx_log, {{"--output", o.output}});
    if (o.tx_log == o.output) throw FileError("--tx-log '" + o.tx_log + "': is also --output");
  }

  // Outputs, all opened before the loop, are written beside their targets and renamed in
  // at the end (live: after SIGINT/SIGTERM), so no failure or stop leaves a partial file
  // or a truncated old one (a killed process leaves only its hidden temporary file).
  std::FILE* out = stdout;
  // A 1 MB stdio buffer for the CSV file (a replay writes ~200 kB/s of log time): 256 times
  // fewer write calls than the default. Declared first, so it outlives the FILE.
  std::vector<char> out_buffer;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out_file(nullptr, &std::fclose);
  std::unique_ptr<StagedFile> staged_output, staged_tx_log;
  if (!o.output.empty()) {
    staged_output = std::make_unique<StagedFile>("--output", o.output);
    const std::string path = staged_output->path();
    out_file.reset(std::fopen(path.c_str(), "w"));
    if (!out_file) throw FileError("--output '" + o.output + "': cannot open for writing: " + std::strerror(errno));
    out = out_file.get();
    out_buffer.resize(std::size_t{1} << 20);
    std::setvbuf(out, out_buffer.data(), _IOFBF, out_buffer.size());
  }
  pipeline::CsvEstimateWriter csv(out);  // header once every input is open (no header on failure)
  std::unique_ptr<pipeline::EstimateFrameEncoder> encoder;
  std::unique_ptr<CanTransmitter> tx;
  std::unique_ptr<can::CandumpWriter> tx_log;
  if (!o.tx.empty() || !o.tx_log.empty()) {
    std::string dbc_dir = o.dbc_dir;
    if (dbc_dir.empty() && !cc.buses.empty() && !cc.buses[0].dbc_paths.empty()) {
      const std::string& first = cc.buses[0].dbc_paths[0];  // next to the bus DBCs
      dbc_dir = first.substr(0, first.rfind('/'));
    }
    const std::string path = dbc_dir.empty() ? pipeline::installed_output_dbc_path() : dbc_dir + "/estimator_output.dbc";
    encoder = std::make_unique<pipeline::EstimateFrameEncoder>(can::load_dbc(path), pipe.estimator().fault_flags());
    if (!o.tx.empty()) tx = std::make_unique<CanTransmitter>(o.tx);
    if (!o.tx_log.empty()) {
      staged_tx_log = std::make_unique<StagedFile>("--tx-log", o.tx_log);
      tx_log = std::make_unique<can::CandumpWriter>(staged_tx_log->path());
    }
  }
  const std::string tx_name = o.tx.empty() ? std::string("tx") : o.tx;
  std::uint64_t tx_log_frames = 0;
  bool write_failed = false;
  // The header goes out with the first estimate in a replay, so an unusable log leaves
  // stdout empty too.
  bool header_done = false;
  auto sink = [&](const pipeline::Estimate& est) noexcept {
    if (!header_done) {
      header_done = true;
      if (!csv.write_header()) write_failed = true;
    }
    if (!csv.write(est.state)) write_failed = true;
    if (encoder) {
      can::Frame frames[2];
      const std::int64_t t_ns = est.supervised.t_ns;
      const std::size_t n = encoder->encode(est.state, t_ns, frames);
      for (std::size_t i = 0; i < n; ++i) {
        if (tx) tx->send(frames[i]);
        if (tx_log && tx_log->write(frames[i], tx_name)) ++tx_log_frames;
      }
    }
  };

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  if (!o.can.empty()) {
    // Live: one reader over all configured buses, in bus order.
    std::vector<std::string> interfaces;
    for (const auto& [name, iface] : o.can) {
      bool known = false;
      for (const auto& b : cc.buses) known = known || b.name == name;
      if (!known) {
        std::string names;
        for (const auto& b : cc.buses) names += (names.empty() ? "" : ", ") + b.name;
        throw UsageError("--can '" + name + "=" + iface + "': unknown bus '" + name + "' (configured: " + names + ")");
      }
    }
    for (const auto& b : cc.buses) {
      std::string iface = b.interface;
      for (const auto& [name, i] : o.can) {
        if (name == b.name) iface = i;
      }
      if (iface.empty()) throw UsageError("--can: no interface for bus '" + b.name + "' (give " + b.name + "=IFACE)");
      interfaces.push_back(iface);
    }
    const can::SocketCanOptions opts = pipeline::live_options(pipe, std::move(interfaces));
    can::SocketCanReader reader(opts);  // throws SocketCanError (EAFNOSUPPORT, ENODEV, ...)
    // The CANopen master (NMT start, SYNC) sends on the tie-rod bus.
    std::unique_ptr<CanTransmitter> master;
    if (cc.tie_rod.enabled) master = std::make_unique<CanTransmitter>(opts.interfaces[cc.tie_rod.bus]);
    header_done = true;
    if (!csv.write_header()) write_failed = true;
    pipeline::LiveLoop loop(reader, pipe);
    auto send = [&](const can::Frame& f) noexcept {
      if (master) master->send(f);
    };
    while (!g_stop) {
      if (loop.step(2, realtime_ns, sink, send) == can::PollStatus::failed) break;
    }
    std::fflush(out);
    print_summary(cfg, pipe, nullptr, tx.get(), tx_log_frames, g_stop != 0);
  } else {
    pipeline::CandumpReplay replay(logs, cc);
    bool first = true;  // --realtime: the first frame sets the clock origin
    std::int64_t first_log_ns = 0, first_clock_ns = 0;
    // --realtime: each frame waits for its time since the first frame, on the monotonic clock.
    auto pace = [&](const can::Frame& frame) noexcept {
      if (g_stop) return false;
      if (!o.realtime) return true;
      if (first) {
        first = false;
        first_log_ns = frame.t_ns;
        first_clock_ns = monotonic_ns();
      }
      const std::int64_t due = first_clock_ns + (frame.t_ns - first_log_ns);
      for (std::int64_t now = monotonic_ns(); now < due && !g_stop; now = monotonic_ns()) {
        const std::int64_t wait = due - now;
        timespec ts{static_cast<time_t>(wait / 1000000000), static_cast<long>(wait % 1000000000)};
        nanosleep(&ts, nullptr);
      }
      return g_stop == 0;
    };
    pipeline::run_replay(replay, pipe, sink, pace);
    std::fflush(out);
    if (!g_stop && pipe.counters().frames_per_bus.size() == cc.buses.size()) {
      std::uint64_t taken = 0;
      for (const auto n : pipe.counters().frames_per_bus) taken += n;
      if (taken == 0) throw FileError(unusable_log_message(logs, replay, cc));
    }
    if (!header_done && !csv.write_header()) write_failed = true;  // a log too short for one estimate
    print_summary(cfg, pipe, &replay, tx.get(), tx_log_frames, g_stop != 0);
  }
  if (write_failed) {
    std::fprintf(stderr, "tyrefric-ecu: writing the CSV failed (disk full or closed pipe)\n");
    return 1;
  }
  if (tx_log) tx_log->close();
  if (out_file) {
    std::FILE* f = out_file.release();
    if (std::fclose(f) != 0) throw FileError("--output '" + o.output + "': write failed: " + std::strerror(errno));
  }
  if (staged_output) staged_output->commit();
  if (staged_tx_log) staged_tx_log->commit();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse_args(argc, argv));
  } catch (const UsageError& e) {
    std::fprintf(stderr, "tyrefric-ecu: %s (see tyrefric-ecu --help)\n", e.what());
    return 2;
  } catch (const FileError& e) {
    std::fprintf(stderr, "tyrefric-ecu: %s\n", e.what());
    return 2;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "tyrefric-ecu: configuration: %s\n", e.what());
    return 2;
  } catch (const can::SocketCanError& e) {
    std::fprintf(stderr, "tyrefric-ecu: %s [%s]\n", e.what(), can::to_string(e.kind()));
    if (e.kind() == can::SocketCanErrorKind::no_pf_can) {
      std::fprintf(stderr, "tyrefric-ecu: live CAN is not possible on this machine; --replay LOG runs from a candump log\n");
    }
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tyrefric-ecu: %s\n", e.what());
    return 1;
  }
}
