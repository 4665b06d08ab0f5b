#include "tyrefric/pipeline/candump_replay.hpp"

#include <array>
#include <stdexcept>

namespace tyrefric::pipeline {

struct CandumpReplay::Source {
  std::string path;
  can::CandumpReader reader;
  int pinned = -1;
  std::array<std::uint8_t, 256> bus_of{};  // reader's interface index → config bus (kUnknownBus)
  std::array<bool, 256> seen{};            // reader's interface index carried a frame
  bool has_frame = false;
  bool done = false;
  can::Frame frame;
  std::vector<std::pair<std::string, std::uint8_t>> names;  // for DROPCOUNT lines (no index given)
  // Few kept line errors: the reader stores them as it meets them (all are counted).
  Source(const std::string& p, int bus) : path(p), reader(p, can::CandumpReaderOptions{false, 16}), pinned(bus) {
    bus_of.fill(kUnknownBus);
  }
  std::uint8_t bus_named(std::string_view name) const noexcept {
    for (const auto& [n, b] : names) {
      if (n == name) return b;
    }
    return kUnknownBus;
  }
};

std::vector<ReplayLog> logs_by_bus_name(const can::CanConfig& config,
                                        const std::vector<std::pair<std::string, std::string>>& log_by_bus) {
  std::vector<ReplayLog> out;
  for (const auto& [name, path] : log_by_bus) {
    int found = -1;
    std::string known;
    for (std::size_t b = 0; b < config.buses.size(); ++b) {
      if (config.buses[b].name == name) found = static_cast<int>(b);
      known += (known.empty() ? "" : ", ") + config.buses[b].name;
    }
    if (found < 0) throw std::invalid_argument("log for bus '" + name + "': expected one of the configured buses (" + known + ")");
    out.push_back({path, found});
  }
  return out;
}

CandumpReplay::CandumpReplay(const std::vector<ReplayLog>& logs, const can::CanConfig& config) {
  if (logs.empty()) throw std::invalid_argument("replay: expected at least one candump log");
  for (const auto& log : logs) {
    if (log.bus >= static_cast<int>(config.buses.size())) throw std::invalid_argument("replay: bus index out of range");
    auto s = std::make_unique<Source>(log.path, log.bus);
    if (log.bus < 0) {
      // Pre-register every name a bus may appear under: no allocation while reading.
      for (std::size_t b = 0; b < config.buses.size(); ++b) {
        const auto bus = static_cast<std::uint8_t>(b);
        s->bus_of[s->reader.add_interface(config.buses[b].name)] = bus;
        s->names.emplace_back(config.buses[b].name, bus);
        if (!config.buses[b].interface.empty()) {
          s->bus_of[s->reader.add_interface(config.buses[b].interface)] = bus;
          s->names.emplace_back(config.buses[b].interface, bus);
        }
      }
    }
    sources_.push_back(std::move(s));
  }
}

CandumpReplay::~CandumpReplay() = default;

ReplayItem CandumpReplay::next(can::Frame& frame, std::size_t& drop_bus, std::uint64_t& dropped) noexcept {
  // Fill every source's look-ahead; a DROPCOUNT line is reported at once.
  for (auto& sp : sources_) {
    Source& s = *sp;
    while (!s.done && !s.has_frame) {
      can::CandumpRecord rec;
      bool got = false;
      try {
        got = s.reader.next(rec);
      } catch (...) {  // I/O or gzip failure: the file ends here, counted
        ++stats_.read_failures;
        got = false;
      }
      if (!got) {
        s.done = true;
        stats_.bad_lines += s.reader.stats().bad_lines;
        break;
      }
      if (rec.status == can::LineStatus::dropcount) {
        const std::uint8_t bus = s.pinned >= 0 ? static_cast<std::uint8_t>(s.pinned) : s.bus_named(rec.interface);
        if (bus == kUnknownBus) continue;
        stats_.kernel_drops += rec.dropped;
        drop_bus = bus;
        dropped = rec.dropped;
        return ReplayItem::drops;
      }
      if (rec.status != can::LineStatus::frame) continue;
      s.seen[rec.frame.bus] = true;
      const std::uint8_t bus = s.pinned >= 0 ? static_cast<std::uint8_t>(s.pinned) : s.bus_of[rec.frame.bus];
      s.frame = rec.frame;
      s.frame.bus = bus;
      if (bus == kUnknownBus) ++stats_.unknown_interface;
      s.has_frame = true;
    }
  }
  Source* best = nullptr;
  for (auto& sp : sources_) {
    if (sp->has_frame && (!best || sp->frame.t_ns < best->frame.t_ns)) best = sp.get();
  }
  if (!best) return ReplayItem::end;
  frame = best->frame;
  best->has_frame = false;
  ++stats_.frames;
  return ReplayItem::frame;
}

std::vector<std::string> CandumpReplay::error_lines(std::size_t max_per_file) const {
  std::vector<std::string> out;
  for (const auto& s : sources_) {
    std::size_t n = 0;
    for (const auto& e : s->reader.errors()) {
      if (n++ >= max_per_file) break;
      out.push_back(s->path + ":" + std::to_string(e.line) + ": " + can::to_string(e.status));
    }
  }
  return out;
}

std::vector<std::string> CandumpReplay::interfaces_seen() const {
  std::vector<std::string> out;
  for (const auto& s : sources_) {
    const auto& names = s->reader.interfaces();
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (!s->seen[k]) continue;
      bool dup = false;
      for (const auto& n : out) dup = dup || n == names[k];
      if (!dup) out.push_back(names[k]);
    }
  }
  return out;
}

std::uint64_t CandumpReplay::lines() const noexcept {
  std::uint64_t n = 0;
  for (const auto& s : sources_) n += s->reader.stats().lines;
  return n;
}

}  // namespace tyrefric::pipeline
