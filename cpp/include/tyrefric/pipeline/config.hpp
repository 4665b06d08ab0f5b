#pragma once
// The configuration of the whole ECU data path: the estimator's configuration plus the
// optional [can] section saying which bus, message and signal feeds each of the estimator's
// inputs (any row of TYREFRIC_INPUT_SIGNALS except t, drive_torque included), or which come
// through the CANopen tie-rod channel. One file, one validation: the estimator's loader reads
// its sections, the CAN area's parser reads [can] with the channels named after the
// estimator's inputs, and the checks that need both (arm-angle calibration, tie-rod chain
// sensitivity) are made here.
#include <optional>
#include <string>
#include <string_view>

#include "tyrefric/can/signal_supervisor.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

namespace tyrefric::pipeline {

struct PipelineConfig : estimator::EstimatorConfig {
  std::optional<can::CanConfig> can;  // [can]; channel c feeds estimator::Signal c
  std::string dbc_directory;          // where relative DBC names of [can] were resolved
};

// Supervisor channel of an estimator input (the same number as its stale bit).
inline constexpr std::size_t channel(estimator::Signal s) noexcept { return static_cast<std::size_t>(s); }

// Reads and validates a configuration file; throws ConfigError naming the key path.
// Relative DBC names of [can] resolve against `dbc_directory`; "" = the file's own
// directory's dbc/ if it exists, else the installed share/tyrefric/dbc.
PipelineConfig load_config(const std::string& path, const std::string& dbc_directory = "");
// The same from TOML text (`source_name` appears in syntax errors); "" = installed DBCs.
PipelineConfig load_config_string(std::string_view text, std::string_view source_name = "<string>",
                                  const std::string& dbc_directory = "");

}  // namespace tyrefric::pipeline
