// The live reader's options from the configuration (pipeline/live_loop.hpp).
#include "tyrefric/pipeline/live_loop.hpp"

#include <stdexcept>
#include <utility>

namespace tyrefric::pipeline {

can::SocketCanOptions live_options(const CanEstimatorPipeline& pipe, std::vector<std::string> interfaces) {
  const auto& buses = pipe.supervisor().config().buses;
  if (interfaces.size() != buses.size()) {
    throw std::invalid_argument("live CAN: expected one interface per configured bus (" + std::to_string(buses.size()) +
                                "), got " + std::to_string(interfaces.size()));
  }
  can::SocketCanOptions opts;
  opts.interfaces = std::move(interfaces);
  opts.filters = pipe.supervisor().needed_ids();
  for (const auto& b : buses) opts.fd.push_back(b.fd);
  opts.timestamps = can::TimestampMode::software;
  return opts;
}

}  // namespace tyrefric::pipeline
