#pragma once
// The estimator's inputs and outputs as descriptor tables, generated from estimator/schema.hpp:
// what the CSV writers, the CAN output encoder and the Python bindings iterate instead of
// restating the names. Constant data, no allocation: usable on the real-time path.
#include <cstddef>
#include <cstdint>

#include "tyrefric/estimator/friction_estimator.hpp"
#include "tyrefric/estimator/schema.hpp"

namespace tyrefric::estimator {

enum class Presence : std::uint8_t { required, optional };

struct InputDescriptor {
  Signal signal;
  const char* name;
  Presence presence;
  const char* unit;
  const char* description;
  double SensorSample::*member;
};

inline constexpr InputDescriptor kInputSignals[] = {
#define TYREFRIC_X(name, presence, unit, doc) \
  InputDescriptor{Signal::name, #name, Presence::presence, unit, doc, &SensorSample::name},
    TYREFRIC_INPUT_SIGNALS(TYREFRIC_X)
#undef TYREFRIC_X
};
static_assert(sizeof(kInputSignals) / sizeof(kInputSignals[0]) == kSignalCount);

enum class ColumnKind : std::uint8_t { real, flags };
enum class Wheel : std::uint8_t { none, fl, fr };

// One output column. `value` gives it as a double (flag words are exact in a double);
// `flags` gives a flag column's word (nullptr for real columns).
struct OutputColumn {
  const char* name;
  ColumnKind kind;
  Wheel wheel;
  const char* unit;
  const char* can_signal;  // DBC signal suffix in estimator_output.dbc (wheel columns), or nullptr
  const char* description;
  double (*value)(const FrictionState&) noexcept;
  std::uint32_t (*flags)(const FrictionState&) noexcept;
};

// Every column in order: t, the per-wheel outputs (<name>_fl, <name>_fr each), the vehicle
// outputs, then flags_fl, flags_fr, vehicle_flags.
inline constexpr OutputColumn kOutputColumns[] = {
    OutputColumn{"t", ColumnKind::real, Wheel::none, "s", nullptr, "time stamp",
                 [](const FrictionState& s) noexcept { return s.t; }, nullptr},
#define TYREFRIC_X(name, unit, can_signal, doc)                                                          \
  OutputColumn{#name "_fl", ColumnKind::real, Wheel::fl, unit, can_signal, doc,                          \
               [](const FrictionState& s) noexcept { return s.fl.name; }, nullptr},                     \
      OutputColumn{#name "_fr", ColumnKind::real, Wheel::fr, unit, can_signal, doc,                      \
                   [](const FrictionState& s) noexcept { return s.fr.name; }, nullptr},
    TYREFRIC_WHEEL_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
#define TYREFRIC_X(name, unit, doc)                                  \
  OutputColumn{#name, ColumnKind::real, Wheel::none, unit, nullptr, doc, \
               [](const FrictionState& s) noexcept { return s.vehicle.name; }, nullptr},
    TYREFRIC_VEHICLE_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
    OutputColumn{"flags_fl", ColumnKind::flags, Wheel::fl, "Flag bits", nullptr, "front-left validity flags",
                 [](const FrictionState& s) noexcept { return static_cast<double>(s.fl.flags); },
                 [](const FrictionState& s) noexcept { return s.fl.flags; }},
    OutputColumn{"flags_fr", ColumnKind::flags, Wheel::fr, "Flag bits", nullptr, "front-right validity flags",
                 [](const FrictionState& s) noexcept { return static_cast<double>(s.fr.flags); },
                 [](const FrictionState& s) noexcept { return s.fr.flags; }},
    OutputColumn{"vehicle_flags", ColumnKind::flags, Wheel::none, "Flag bits", nullptr, "vehicle-level validity flags",
                 [](const FrictionState& s) noexcept { return static_cast<double>(s.vehicle.flags); },
                 [](const FrictionState& s) noexcept { return s.vehicle.flags; }},
};
inline constexpr std::size_t kOutputColumnCount = sizeof(kOutputColumns) / sizeof(kOutputColumns[0]);
inline constexpr std::size_t kFlagColumnCount = 3;
inline constexpr std::size_t kRealColumnCount = kOutputColumnCount - kFlagColumnCount;

}  // namespace tyrefric::estimator
