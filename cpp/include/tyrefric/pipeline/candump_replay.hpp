#pragma once
// Replay of candump logs into the pipeline: one file with every bus (interface names are
// matched against the config's bus names and interfaces), or one file per bus (all its
// frames go to that bus, whatever the interface is called). Several files are merged by
// time stamp. next() is noexcept and, after construction, allocation-free (every expected
// interface name is registered with the readers up front).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tyrefric/can/candump_log.hpp"
#include "tyrefric/can/signal_supervisor.hpp"

namespace tyrefric::pipeline {

struct ReplayLog {
  std::string path;
  int bus = -1;  // index into CanConfig::buses; -1 = by each line's interface name
};

// The logs for `log_by_bus` = {bus name → path}; throws std::invalid_argument naming an
// unknown bus.
std::vector<ReplayLog> logs_by_bus_name(const can::CanConfig& config,
                                        const std::vector<std::pair<std::string, std::string>>& log_by_bus);

enum class ReplayItem : std::uint8_t { frame, drops, end };

struct ReplayStats {
  std::uint64_t frames = 0;
  std::uint64_t bad_lines = 0;          // counted and skipped by the readers
  std::uint64_t unknown_interface = 0;  // frames of an interface no bus is configured for (bus = 255)
  std::uint64_t kernel_drops = 0;       // DROPCOUNT totals
  std::uint64_t read_failures = 0;      // a file that failed mid-read (ended early)
};

class CandumpReplay {
 public:
  static constexpr std::uint8_t kUnknownBus = 255;
  CandumpReplay(const std::vector<ReplayLog>& logs, const can::CanConfig& config);
  ~CandumpReplay();

  // The next frame (by time stamp across the files) or drop report (bus, count).
  ReplayItem next(can::Frame& frame, std::size_t& drop_bus, std::uint64_t& dropped) noexcept;

  const ReplayStats& stats() const noexcept { return stats_; }
  // First bad line of each file ("path:line: status"), for the summary.
  std::vector<std::string> error_lines(std::size_t max_per_file = 5) const;
  // Interface names that carried at least one frame, over all files (in order of first
  // appearance per file), so an unusable log can say what it holds.
  std::vector<std::string> interfaces_seen() const;
  // Lines read over all files (frames, drops, comments and bad lines).
  std::uint64_t lines() const noexcept;

 private:
  struct Source;
  bool refill(Source& s) noexcept;
  std::vector<std::unique_ptr<Source>> sources_;
  ReplayStats stats_;
};

}  // namespace tyrefric::pipeline
