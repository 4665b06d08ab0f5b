#include "tyrefric/estimator/flags.hpp"

namespace tyrefric::estimator {

const char* to_string(Flag flag) noexcept {
  for (const auto& d : kFlagTable) {
    if (d.flag == flag) return d.name;
  }
  return "unknown";
}

std::vector<std::string> flag_names(std::uint32_t mask) {
  std::vector<std::string> out;
  for (Flag f : kAllFlags) {
    if (has(mask, f)) out.emplace_back(to_string(f));
  }
  return out;
}

}  // namespace tyrefric::estimator
