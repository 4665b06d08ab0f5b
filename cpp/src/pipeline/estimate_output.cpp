#include "tyrefric/pipeline/estimate_output.hpp"

#include <cmath>
#include <stdexcept>

namespace tyrefric::pipeline {
namespace {

using estimator::FrictionState;
using estimator::WheelState;

struct Column {
  const char* name;
  double (*get)(const FrictionState&);
};

#define TYREFRIC_WHEEL(field)                                                                          \
  Column{#field "_fl", [](const FrictionState& s) { return static_cast<double>(s.fl.field); }}, \
      Column{#field "_fr", [](const FrictionState& s) { return static_cast<double>(s.fr.field); }}
#define TYREFRIC_VEHICLE(field) Column{#field, [](const FrictionState& s) { return static_cast<double>(s.vehicle.field); }}

// Same order as the Python binding's OUTPUT_COLUMNS (tests compare the two).
const Column kColumns[kFloatColumnCount] = {
    Column{"t", [](const FrictionState& s) { return s.t; }},
    TYREFRIC_WHEEL(mu_potential), TYREFRIC_WHEEL(mu_potential_std), TYREFRIC_WHEEL(mu_potential_mz),
    TYREFRIC_WHEEL(mu_potential_fy), TYREFRIC_WHEEL(mu_potential_sample_std), TYREFRIC_WHEEL(time_since_update),
    TYREFRIC_WHEEL(mu_used), TYREFRIC_WHEEL(mu_available), TYREFRIC_WHEEL(adhesion_fraction),
    TYREFRIC_WHEEL(transition_point), TYREFRIC_WHEEL(trail), TYREFRIC_WHEEL(half_contact_length),
    TYREFRIC_WHEEL(fz), TYREFRIC_WHEEL(fy), TYREFRIC_WHEEL(mz_total), TYREFRIC_WHEEL(mz_caster),
    TYREFRIC_WHEEL(mz_vertical), TYREFRIC_WHEEL(mz_pneumatic), TYREFRIC_WHEEL(mz_tyre), TYREFRIC_WHEEL(caster),
    TYREFRIC_WHEEL(kingpin), TYREFRIC_WHEEL(tie_rod_lever_arm), TYREFRIC_WHEEL(zero_slip_trail_learned),
    TYREFRIC_WHEEL(mu_potential_lower), TYREFRIC_WHEEL(slip_angle), TYREFRIC_WHEEL(lateral_force_share),
    TYREFRIC_VEHICLE(steering_angle), TYREFRIC_VEHICLE(vx), TYREFRIC_VEHICLE(vy), TYREFRIC_VEHICLE(sideslip_angle),
    TYREFRIC_VEHICLE(slip_angle_front), TYREFRIC_VEHICLE(slip_angle_rear), TYREFRIC_VEHICLE(fy_front),
    TYREFRIC_VEHICLE(fy_rear), TYREFRIC_VEHICLE(yaw_acceleration),
};
#undef TYREFRIC_WHEEL
#undef TYREFRIC_VEHICLE

const char* const kFlagNames[kFlagColumnCount] = {"flags_fl", "flags_fr", "vehicle_flags"};

int signal_index(const can::Database& db, int message, const std::string& name) {
  const auto& m = db.messages[static_cast<std::size_t>(message)];
  for (std::size_t i = 0; i < m.signals.size(); ++i) {
    if (m.signals[i].name == name) return static_cast<int>(i);
  }
  throw std::invalid_argument(db.source + ": message " + m.name + " has no signal " + name +
                              " (expected the bundled estimator_output.dbc)");
}

}  // namespace

const char* estimate_column_name(std::size_t i) noexcept {
  if (i < kFloatColumnCount) return kColumns[i].name;
  if (i < kFloatColumnCount + kFlagColumnCount) return kFlagNames[i - kFloatColumnCount];
  return "";
}

void estimate_values(const FrictionState& state, double* floats, std::uint32_t* flags) noexcept {
  for (std::size_t i = 0; i < kFloatColumnCount; ++i) floats[i] = kColumns[i].get(state);
  flags[0] = state.fl.flags;
  flags[1] = state.fr.flags;
  flags[2] = state.vehicle.flags;
}

bool CsvEstimateWriter::write_header() noexcept {
  for (std::size_t i = 0; i < kFloatColumnCount + kFlagColumnCount; ++i) {
    if (std::fputs(estimate_column_name(i), out_) < 0) return false;
    if (std::fputc(i + 1 < kFloatColumnCount + kFlagColumnCount ? ',' : '\n', out_) == EOF) return false;
  }
  return true;
}

bool CsvEstimateWriter::write(const FrictionState& state) noexcept {
  double floats[kFloatColumnCount];
  std::uint32_t flags[kFlagColumnCount];
  estimate_values(state, floats, flags);
  std::size_t n = 0;
  const std::size_t cap = sizeof(line_);
  for (std::size_t i = 0; i < kFloatColumnCount; ++i) {
    const int w = std::snprintf(line_ + n, cap - n, "%.17g,", floats[i]);
    if (w < 0 || static_cast<std::size_t>(w) >= cap - n) return false;
    n += static_cast<std::size_t>(w);
  }
  const int w = std::snprintf(line_ + n, cap - n, "%u,%u,%u\n", flags[0], flags[1], flags[2]);
  if (w < 0 || static_cast<std::size_t>(w) >= cap - n) return false;
  n += static_cast<std::size_t>(w);
  return std::fwrite(line_, 1, n, out_) == n;
}

EstimateFrameEncoder::EstimateFrameEncoder(const can::Database& output_dbc) : decoder_(output_dbc) {
  const char* names[2] = {"Estimate_FL", "Estimate_FR"};
  const char* prefix[2] = {"FL_", "FR_"};
  for (int w = 0; w < 2; ++w) {
    const can::Message* m = output_dbc.find(std::string_view(names[w]));
    if (!m) throw std::invalid_argument(output_dbc.source + ": no message " + names[w] + " (expected the bundled estimator_output.dbc)");
    Wheel& wh = wheels_[w];
    wh.message = static_cast<int>(m - output_dbc.messages.data());
    wh.count = m->signals.size();
    if (wh.count > 64) throw std::invalid_argument(output_dbc.source + ": too many signals in " + names[w]);
    const std::string p = prefix[w];
    wh.mu = signal_index(output_dbc, wh.message, p + "MuPotential");
    wh.std = signal_index(output_dbc, wh.message, p + "MuPotentialStd");
    wh.used = signal_index(output_dbc, wh.message, p + "MuUsed");
    wh.lambda = signal_index(output_dbc, wh.message, p + "AdhesionFraction");
    wh.flags = signal_index(output_dbc, wh.message, p + "Flags");
    wh.counter = signal_index(output_dbc, wh.message, p + "Counter");
    wh.since = signal_index(output_dbc, wh.message, p + "TimeSinceUpdate");
  }
}

std::size_t EstimateFrameEncoder::encode(const FrictionState& state, std::int64_t t_ns, can::Frame* out) noexcept {
  if (started_ && t_ns < next_ns_) return 0;
  started_ = true;
  next_ns_ = t_ns + kPeriodNs;
  const WheelState* ws[2] = {&state.fl, &state.fr};
  for (int w = 0; w < 2; ++w) {
    const Wheel& wh = wheels_[w];
    for (std::size_t i = 0; i < wh.count; ++i) values_[i] = 0.0;
    // The encoder rounds to the raw step and saturates at the raw range (e.g. 1.5 s).
    values_[wh.mu] = ws[w]->mu_potential;
    values_[wh.std] = ws[w]->mu_potential_std;
    values_[wh.used] = ws[w]->mu_used;
    values_[wh.lambda] = ws[w]->adhesion_fraction;
    values_[wh.flags] = static_cast<double>(ws[w]->flags & 0x3FFFu);  // 14 bits in the DBC
    values_[wh.counter] = static_cast<double>(counter_);
    values_[wh.since] = ws[w]->time_since_update;
    can::Frame& f = out[w];
    f = can::Frame{};
    f.t_ns = t_ns;
    decoder_.encode(wh.message, values_, f);
  }
  counter_ = static_cast<std::uint8_t>((counter_ + 1) & 0x0F);
  return 2;
}

std::string installed_output_dbc_path() {
#ifdef TYREFRIC_INSTALL_DATADIR
  return std::string(TYREFRIC_INSTALL_DATADIR) + "/dbc/estimator_output.dbc";
#else
  return "estimator_output.dbc";
#endif
}

}  // namespace tyrefric::pipeline
