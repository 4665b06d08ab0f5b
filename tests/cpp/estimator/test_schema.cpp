// The data contract (estimator/schema.hpp) and the tables generated from it: names unique,
// fields and columns in step, flag roles giving the blocking and fault sets.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "tyrefric/estimator/columns.hpp"
#include "tyrefric/estimator/flags.hpp"

using namespace tyrefric::estimator;

TEST(Schema, OutputColumnsAreUniqueAndReadTheirFields) {
  std::set<std::string> names;
  for (const auto& c : kOutputColumns) EXPECT_TRUE(names.insert(c.name).second) << c.name;
  EXPECT_EQ(std::string(kOutputColumns[0].name), "t");
  EXPECT_EQ(std::string(kOutputColumns[kOutputColumnCount - 1].name), "vehicle_flags");
  // Each column reads its own field: give every field a distinct value and read it back.
  FrictionState st;
  st.t = 0.5;
  double v = 1.0;
#define TYREFRIC_X(name, unit, can_signal, doc) st.fl.name = v++, st.fr.name = v++;
  TYREFRIC_WHEEL_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
#define TYREFRIC_X(name, unit, doc) st.vehicle.name = v++;
  TYREFRIC_VEHICLE_OUTPUTS(TYREFRIC_X)
#undef TYREFRIC_X
  st.fl.flags = 7, st.fr.flags = 9, st.vehicle.flags = 16;
  double expected = 1.0;
  EXPECT_EQ(kOutputColumns[0].value(st), 0.5);
  for (std::size_t i = 1; i < kRealColumnCount; ++i) EXPECT_EQ(kOutputColumns[i].value(st), expected++) << kOutputColumns[i].name;
  EXPECT_EQ(kOutputColumns[kRealColumnCount].flags(st), 7u);
  EXPECT_EQ(kOutputColumns[kRealColumnCount + 1].flags(st), 9u);
  EXPECT_EQ(kOutputColumns[kRealColumnCount + 2].flags(st), 16u);
  // Per-wheel columns come in _fl/_fr pairs of the same row.
  for (std::size_t i = 1; i + 1 < kRealColumnCount; ++i) {
    if (kOutputColumns[i].wheel != Wheel::fl) continue;
    const std::string fl = kOutputColumns[i].name, fr = kOutputColumns[i + 1].name;
    EXPECT_EQ(fl.substr(0, fl.size() - 3) + "_fr", fr);
  }
}

TEST(Schema, InputsMapToTheirFieldsInStaleBitOrder) {
  SensorSample s;
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    EXPECT_EQ(static_cast<std::size_t>(kInputSignals[i].signal), i);
    EXPECT_STREQ(to_string(kInputSignals[i].signal), kInputSignals[i].name);
    // Optional inputs default to NaN (not available), required ones to 0.
    const double d = s.*kInputSignals[i].member;
    EXPECT_EQ(std::isnan(d), kInputSignals[i].presence == Presence::optional) << kInputSignals[i].name;
  }
  EXPECT_STREQ(kInputSignals[kSignalCount - 1].name, "drive_torque");
}

TEST(Schema, FlagRolesGiveTheBlockingAndFaultSets) {
  std::uint32_t seen = 0;
  for (const auto& f : kFlagTable) {
    EXPECT_EQ(seen & bit(f.flag), 0u) << f.name;  // one bit each
    seen |= bit(f.flag);
    EXPECT_STREQ(to_string(f.flag), f.name);
  }
  EXPECT_EQ(seen, kDefinedFlags);
  // The sets as the thesis' regimes and the monitors' faults (docs/monitors.md), written out.
  const std::uint32_t regimes = bit(Flag::insufficient_excitation) | bit(Flag::inconsistent_sign) |
                                bit(Flag::trail_above_adhesion_limit) | bit(Flag::low_speed);
  const std::uint32_t faults = bit(Flag::stale_input) | bit(Flag::input_out_of_range) |
                               bit(Flag::wheel_load_out_of_range) | bit(Flag::tie_rod_offset_drift) |
                               bit(Flag::tie_rod_clipping) | bit(Flag::amplifier_reset) |
                               bit(Flag::wheel_load_implausible) | bit(Flag::signal_stuck) | bit(Flag::signal_jump) |
                               bit(Flag::time_base_fault) | bit(Flag::longitudinal_slip) |
                               bit(Flag::kinematics_inconsistent);
  EXPECT_EQ(kFaultFlags, faults);
  EXPECT_EQ(kBlockingFlags, faults | regimes);
  EXPECT_FALSE(kBlockingFlags & bit(Flag::full_sliding));
}
