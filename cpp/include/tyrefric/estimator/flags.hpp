#pragma once
// Named validity bits of the estimator's output (docs/method.md 6, "Regimes and validity"),
// generated from TYREFRIC_FLAGS in estimator/schema.hpp (names, numbers, roles, meaning).
// A wheel's mask says why its friction potential was or was not updated on this sample;
// kBlockingFlags lists the bits that make a sample invalid; the others are informational.
#include <cstdint>
#include <string>
#include <vector>

#include "tyrefric/estimator/schema.hpp"

namespace tyrefric::estimator {

enum class Flag : std::uint32_t {
#define TYREFRIC_X(name, number, role, doc) name = 1u << number,
  TYREFRIC_FLAGS(TYREFRIC_X)
#undef TYREFRIC_X
};

inline constexpr std::uint32_t bit(Flag f) noexcept { return static_cast<std::uint32_t>(f); }
inline constexpr bool has(std::uint32_t mask, Flag f) noexcept { return (mask & bit(f)) != 0; }

// What a flag means for the sample (schema.hpp): informational, a regime or a fault.
enum class FlagRole : std::uint8_t { info, regime, fault };

struct FlagDescriptor {
  Flag flag;
  const char* name;
  FlagRole role;
  const char* description;
};

// All flags in bit order, for decoders.
inline constexpr FlagDescriptor kFlagTable[] = {
#define TYREFRIC_X(name, number, role, doc) FlagDescriptor{Flag::name, #name, FlagRole::role, doc},
    TYREFRIC_FLAGS(TYREFRIC_X)
#undef TYREFRIC_X
};
inline constexpr Flag kAllFlags[] = {
#define TYREFRIC_X(name, number, role, doc) Flag::name,
    TYREFRIC_FLAGS(TYREFRIC_X)
#undef TYREFRIC_X
};
inline constexpr std::size_t kFlagCount = sizeof(kAllFlags) / sizeof(kAllFlags[0]);

namespace detail {
constexpr std::uint32_t flags_with(bool regime, bool fault) noexcept {
  std::uint32_t mask = 0;
  for (const auto& d : kFlagTable) {
    if ((regime && d.role == FlagRole::regime) || (fault && d.role == FlagRole::fault)) mask |= bit(d.flag);
  }
  return mask;
}
}  // namespace detail

// Flags that stop a sample from reaching the fusion: regimes and faults (full_sliding does not
// block: its Fy route is used).
inline constexpr std::uint32_t kBlockingFlags = detail::flags_with(true, true);
// Faults: while one is active the fused estimate is "unknown" (estimate_invalid), not merely held.
inline constexpr std::uint32_t kFaultFlags = detail::flags_with(false, true);
// Every defined bit.
inline constexpr std::uint32_t kDefinedFlags = [] {
  std::uint32_t mask = 0;
  for (Flag f : kAllFlags) mask |= bit(f);
  return mask;
}();

const char* to_string(Flag flag) noexcept;
// Names of the set bits in bit order (allocates: not for the real-time path).
std::vector<std::string> flag_names(std::uint32_t mask);

}  // namespace tyrefric::estimator
