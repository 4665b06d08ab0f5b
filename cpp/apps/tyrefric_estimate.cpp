// tyrefric_estimate: run the friction estimator over a CSV of physical signals (METHOD.md 1
// column names; header required; wheel_speed_* and stale_signals optional) and write every
// output column as CSV with round-trip precision. The ECU prototype's offline twin of
// tyrefric.Estimator.run, and the C++ side of the cross-language identity test.
//
//   tyrefric_estimate [--config FILE] [INPUT.csv|-] [OUTPUT.csv|-]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

using namespace tyrefric::estimator;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double* slot(SensorSample& s, const std::string& name) {
  static const char* names[] = {"t", "steering_wheel_angle", "ay", "yaw_rate", "vx_sensor", "vy_sensor",
                                "tie_rod_force_fl", "tie_rod_force_fr", "arm_angle_fl", "arm_angle_fr",
                                "wheel_speed_fl", "wheel_speed_fr", "wheel_speed_rl", "wheel_speed_rr"};
  double* slots[] = {&s.t, &s.steering_wheel_angle, &s.ay, &s.yaw_rate, &s.vx_sensor, &s.vy_sensor,
                     &s.tie_rod_force_fl, &s.tie_rod_force_fr, &s.arm_angle_fl, &s.arm_angle_fr,
                     &s.wheel_speed_fl, &s.wheel_speed_fr, &s.wheel_speed_rl, &s.wheel_speed_rr};
  for (int i = 0; i < 14; ++i) {
    if (name == names[i]) return slots[i];
  }
  return nullptr;
}

void write_header(std::ostream& out) {
  out << "t";
  for (const char* w : {"fl", "fr"}) {
    for (const char* c : {"fz", "fy", "mz_total", "mz_caster", "mz_vertical", "mz_pneumatic", "mz_tyre",
                          "half_contact_length", "trail", "adhesion_fraction", "transition_point", "mu_used",
                          "mu_potential_mz", "mu_potential_fy", "mu_potential_sample_std", "mu_potential",
                          "mu_potential_std", "time_since_update", "mu_available", "caster", "kingpin",
                          "tie_rod_lever_arm", "zero_slip_trail_learned", "mu_potential_lower", "slip_angle",
                          "lateral_force_share", "flags"}) {
      out << "," << c << "_" << w;
    }
  }
  for (const char* c : {"steering_angle", "vx", "vy", "sideslip_angle", "slip_angle_front", "slip_angle_rear",
                        "fy_front", "fy_rear", "yaw_acceleration", "vehicle_flags"}) {
    out << "," << c;
  }
  out << "\n";
}

void write_row(std::ostream& out, const FrictionState& st) {
  char buf[40];
  const auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out << buf;
  };
  num(st.t);
  for (const WheelState* w : {&st.fl, &st.fr}) {
    for (double v : {w->fz, w->fy, w->mz_total, w->mz_caster, w->mz_vertical, w->mz_pneumatic, w->mz_tyre,
                     w->half_contact_length, w->trail, w->adhesion_fraction, w->transition_point, w->mu_used,
                     w->mu_potential_mz, w->mu_potential_fy, w->mu_potential_sample_std, w->mu_potential,
                     w->mu_potential_std, w->time_since_update, w->mu_available, w->caster, w->kingpin,
                     w->tie_rod_lever_arm, w->zero_slip_trail_learned, w->mu_potential_lower, w->slip_angle,
                     w->lateral_force_share}) {
      out << ",";
      num(v);
    }
    out << "," << w->flags;
  }
  const VehicleState& v = st.vehicle;
  for (double x : {v.steering_angle, v.vx, v.vy, v.sideslip_angle, v.slip_angle_front, v.slip_angle_rear, v.fy_front,
                   v.fy_rear, v.yaw_acceleration}) {
    out << ",";
    num(x);
  }
  out << "," << v.flags << "\n";
}

int usage() {
  std::cerr << "usage: tyrefric_estimate [--config FILE] [INPUT.csv|-] [OUTPUT.csv|-]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path = installed_default_config_path();
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (a == "-h" || a == "--help") {
      return usage();
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() > 2) return usage();
  try {
    const EstimatorConfig config = load_config(config_path);
    std::ifstream in_file;
    std::ofstream out_file;
    std::istream* in = &std::cin;
    std::ostream* out = &std::cout;
    if (!positional.empty() && positional[0] != "-") {
      in_file.open(positional[0]);
      if (!in_file) throw std::runtime_error("cannot open " + positional[0]);
      in = &in_file;
    }
    if (positional.size() == 2 && positional[1] != "-") {
      out_file.open(positional[1]);
      if (!out_file) throw std::runtime_error("cannot open " + positional[1]);
      out = &out_file;
    }
    std::string line;
    if (!std::getline(*in, line)) throw std::runtime_error("empty input: expected a header line");
    const std::vector<std::string> header = split(line);
    for (const char* required : {"t", "steering_wheel_angle", "ay", "yaw_rate", "vx_sensor", "vy_sensor",
                                 "tie_rod_force_fl", "tie_rod_force_fr", "arm_angle_fl", "arm_angle_fr"}) {
      bool found = false;
      for (const auto& h : header) found = found || h == required;
      if (!found) throw std::runtime_error(std::string("missing input column '") + required + "'");
    }
    FrictionEstimator estimator(config);
    write_header(*out);
    std::size_t row = 1;
    while (std::getline(*in, line)) {
      ++row;
      if (line.empty()) continue;
      const std::vector<std::string> cells = split(line);
      if (cells.size() != header.size()) {
        throw std::runtime_error("row " + std::to_string(row) + ": expected " + std::to_string(header.size()) +
                                 " cells, got " + std::to_string(cells.size()));
      }
      SensorSample s;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        if (header[c] == "stale_signals") {
          s.stale_signals = static_cast<std::uint32_t>(std::strtoul(cells[c].c_str(), nullptr, 10));
        } else if (double* p = slot(s, header[c])) {
          *p = std::strtod(cells[c].c_str(), nullptr);  // "nan"/"inf" parse too
        }
      }
      write_row(*out, estimator.step(s));
    }
  } catch (const std::exception& e) {
    std::cerr << "tyrefric_estimate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
