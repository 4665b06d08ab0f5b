// The pipeline's configuration: the estimator's sections, then [can] with the estimator's
// inputs as the supervisor's channels (see pipeline/config.hpp).
#include "tyrefric/pipeline/config.hpp"

#include <cmath>

#include <sys/stat.h>

#include "can/can_config.hpp"
#include "config/table_reader.hpp"
#include "estimator/config_reader.hpp"
#include "pipeline/config_reader.hpp"
#include "tyrefric/estimator/columns.hpp"

namespace tyrefric::pipeline {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::string installed_dbc_directory() {
#ifdef TYREFRIC_INSTALL_DATADIR
  return std::string(TYREFRIC_INSTALL_DATADIR) + "/dbc";
#else
  return "dbc";
#endif
}

bool is_directory(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// [can] through the CAN area's parser, with the estimator's inputs as channels and the chain
// sensitivity of this file's sensors; then the cross-section checks only the whole file can make.
can::CanConfig read_can(const toml::table& table, const estimator::EstimatorConfig& cfg, const std::string& dbc_directory) {
  using estimator::Signal;
  can::CanConfigContext ctx;
  ctx.dbc_directory = dbc_directory;
  for (const auto& in : estimator::kInputSignals) {
    // The time stamp is the tick's, never a signal's.
    ctx.channel_names.emplace_back(in.signal == Signal::t ? "" : in.name);
  }
  ctx.tie_rod_channels = {channel(Signal::tie_rod_force_fl), channel(Signal::tie_rod_force_fr)};
  const double k = cfg.tie_rod.newton_per_volt();
  ctx.tie_rod_sensitivity_n_per_v = {k, k};
  can::CanConfig c = can::parse_can_config(table, ctx);
  // An arm-angle input mapped from the ADC's volts must use the sensor calibration of
  // [sensors.arm_angle] (one calibration, not two that can disagree).
  const double rad_per_v = kDegToRad / cfg.arm_angle.differential_sensitivity_v_per_deg;
  for (const auto& m : c.signals) {
    if (m.channel != channel(Signal::arm_angle_fl) && m.channel != channel(Signal::arm_angle_fr)) continue;
    const std::string key = "can.signals." + m.name;
    const double gain = m.unit_factor * m.gain;  // rad per DBC unit
    if (std::fabs(gain - rad_per_v) > 1e-6 * rad_per_v) {
      throw ConfigError(key + ".gain", "expected " + std::to_string(rad_per_v / m.unit_factor) +
                                           " rad per DBC unit ((pi/180) / sensors.arm_angle.differential_sensitivity_v_per_deg), got " +
                                           std::to_string(m.gain));
    }
    const double bias = -cfg.arm_angle.zero_offset_v * rad_per_v;
    if (std::fabs(m.bias - bias) > 1e-9 + 1e-6 * std::fabs(bias)) {
      throw ConfigError(key + ".bias", "expected " + std::to_string(bias) +
                                           " rad (-sensors.arm_angle.zero_offset_v x gain), got " + std::to_string(m.bias));
    }
  }
  return c;
}

}  // namespace

namespace detail {

PipelineConfig config_from_document(const toml::table& root, std::string source, const std::string& dbc_directory) {
  PipelineConfig cfg;
  static_cast<estimator::EstimatorConfig&>(cfg) = estimator::detail::config_from_document(root, std::move(source));
  cfg.dbc_directory = dbc_directory.empty() ? installed_dbc_directory() : dbc_directory;
  if (const toml::node* node = root.get("can")) {
    const toml::table* can = node->as_table();
    if (!can) throw ConfigError("can", "expected a table, got " + config::describe(*node));
    cfg.can = read_can(*can, cfg, cfg.dbc_directory);
  }
  return cfg;
}

}  // namespace detail

PipelineConfig load_config(const std::string& path, const std::string& dbc_directory) {
  std::string dbc = dbc_directory;
  if (dbc.empty()) {
    const auto slash = path.rfind('/');
    const std::string local = (slash == std::string::npos ? std::string(".") : path.substr(0, slash)) + "/dbc";
    if (is_directory(local)) dbc = local;
  }
  PipelineConfig cfg = detail::config_from_document(estimator::detail::read_config_document(path), path, dbc);
  cfg.document = estimator::detail::read_text(path);
  return cfg;
}

PipelineConfig load_config_string(std::string_view text, std::string_view source_name, const std::string& dbc_directory) {
  PipelineConfig cfg = detail::config_from_document(config::parse_string(text, source_name), std::string(source_name),
                                                    dbc_directory);
  cfg.document = std::string(text);
  return cfg;
}

}  // namespace tyrefric::pipeline
