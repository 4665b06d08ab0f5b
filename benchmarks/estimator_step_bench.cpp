// Time of FrictionEstimator::step per sample, each step timed on its own: p50, p90, p99.9, mean;
// and the same percentiles of a fixed busy loop as long as the median step, timed the same way
// (noise_*: what the machine itself adds, preemption and interrupts, to any interval that long).
//   estimator_step_bench CONFIG.toml INPUTS.f64   rows of the required inputs (estimator/schema.hpp
//                                                 order, raw float64), e.g. a simulated drive
//                                                 written by benchmarks/estimator_bench.py
//   estimator_step_bench [CONFIG.toml] [SAMPLES]  a steady left-hand corner with small noise
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "tyrefric/estimator/columns.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"
#include "tyrefric/geometry/corner_moments.hpp"
#include "tyrefric/tyre/brush.hpp"
#include "tyrefric/tyre/contact_length.hpp"
#include "tyrefric/vehicle/wheel_load.hpp"

using namespace tyrefric;
using namespace tyrefric::estimator;

namespace {

// One consistent sample of a 12 m/s, R 40 m corner at mu 0.8 (brush forward + geometry backwards),
// repeated with sensor noise.
std::vector<SensorSample> steady_corner(const EstimatorConfig& c, long samples) {
  const auto& p = c.vehicle;
  const double vx = 12.0, radius = 40.0, r = vx / radius, ay = vx * r, delta = p.wheelbase() / radius;
  const auto loads = vehicle::load_transfer_wheel_loads(p, ay);
  const double fz[2] = {loads.left, loads.right};
  const double fy_front = p.mass * ay * p.cg_to_rear_axle / (p.wheelbase() * std::cos(delta));
  const vehicle::WheelLoadTable table(c.wheel_load.arm_angles, c.wheel_load.loads, c.wheel_load.valid_min,
                                      c.wheel_load.valid_max);
  const tyre::ContactLength length(tyre::HalfLengthSource::footprint, c.tyre.footprint);
  SensorSample base;
  base.steering_wheel_angle = delta * c.steering.ratio;
  base.ay = ay;
  base.yaw_rate = r;
  base.vx_sensor = vx - r * c.optical_sensor_position.y();
  base.vy_sensor = r * c.optical_sensor_position.x();
  double force[2], arm[2];
  for (int i = 0; i < 2; ++i) {
    const double fy = fy_front * fz[i] / (fz[0] + fz[1]);
    const double lambda = std::cbrt(1.0 - fy / (0.8 * fz[i]));
    const double alpha = std::atan((1.0 - lambda) * 3.0 * 0.8 * fz[i] / 70000.0);
    const auto t = tyre::brush_forward(0.8, fz[i], length.half_length(fz[i]).value, alpha, 70000.0);
    arm[i] = table.arm_angle(fz[i]);
    const geometry::CornerKinematics k(i == 0 ? c.suspension_left : c.suspension_right,
                                       i == 0 ? geometry::Side::left : geometry::Side::right);
    force[i] = k.tie_rod_force(fy, t.mz, fz[i], delta, arm[i]);
  }
  base.tie_rod_force_fl = force[0], base.tie_rod_force_fr = force[1];
  base.arm_angle_fl = arm[0], base.arm_angle_fr = arm[1];
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<SensorSample> inputs(static_cast<std::size_t>(samples), base);
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    SensorSample& s = inputs[k];
    s.t = static_cast<double>(k) * 0.001;
    s.tie_rod_force_fl += 5.0 * noise(rng);
    s.tie_rod_force_fr += 5.0 * noise(rng);
    s.ay += 0.01 * noise(rng);
    s.steering_wheel_angle += 1e-4 * noise(rng);  // a live signal, never "stuck"
  }
  return inputs;
}

// Rows of the required inputs in kInputSignals order.
std::vector<SensorSample> read_inputs(const char* path) {
  std::vector<const InputDescriptor*> required;
  for (const InputDescriptor& d : kInputSignals) {
    if (d.presence == Presence::required) required.push_back(&d);
  }
  std::FILE* f = std::fopen(path, "rb");
  if (!f) {
    std::fprintf(stderr, "estimator_step_bench: cannot open %s\n", path);
    std::exit(2);
  }
  std::vector<SensorSample> inputs;
  std::vector<double> row(required.size());
  while (std::fread(row.data(), sizeof(double), row.size(), f) == row.size()) {
    SensorSample s;
    for (std::size_t i = 0; i < row.size(); ++i) s.*(required[i]->member) = row[i];
    inputs.push_back(s);
  }
  std::fclose(f);
  return inputs;
}

bool is_number(const char* s) {
  char* end = nullptr;
  std::strtol(s, &end, 10);
  return end != s && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : installed_default_config_path();
  const EstimatorConfig c = load_config(path);
  const std::vector<SensorSample> inputs =
      (argc > 2 && !is_number(argv[2])) ? read_inputs(argv[2]) : steady_corner(c, argc > 2 ? std::atol(argv[2]) : 1000000);
  if (inputs.empty()) {
    std::fprintf(stderr, "estimator_step_bench: no input rows\n");
    return 2;
  }

  using clock = std::chrono::steady_clock;
  // Cost of one clock pair, measured the same way (it is part of every per-step time below).
  std::vector<double> empty(10000);
  for (double& e : empty) {
    const auto t0 = clock::now();
    const auto t1 = clock::now();
    e = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  std::sort(empty.begin(), empty.end());

  FrictionEstimator est(c);
  std::vector<double> per_step(inputs.size());
  double checksum = 0.0;
  const auto start = clock::now();
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const auto t0 = clock::now();
    const FrictionState out = est.step(inputs[k]);
    const auto t1 = clock::now();
    checksum += out.fl.mu_potential + out.fr.mu_potential;
    per_step[k] = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  const double total = std::chrono::duration<double, std::nano>(clock::now() - start).count();
  std::sort(per_step.begin(), per_step.end());
  const auto at_of = [](const std::vector<double>& v, double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  };
  const auto at = [&](double q) { return at_of(per_step, q); };

  // The noise floor: a dependent chain of multiply-adds (no memory, no branches to mispredict),
  // its length calibrated to the median step, timed as often as the steps were.
  volatile double seed = 1.0;
  const auto spin = [&](long n) {
    double x = seed;
    for (long i = 0; i < n; ++i) x = x * 0.999999 + 1e-7;
    return x;
  };
  long spin_n = 64;
  for (;;) {
    const auto t0 = clock::now();
    seed = spin(spin_n);
    const double ns = std::chrono::duration<double, std::nano>(clock::now() - t0).count();
    if (ns >= at(0.5) || spin_n > (1L << 30)) break;
    spin_n = static_cast<long>(static_cast<double>(spin_n) * std::max(1.1, std::min(4.0, at(0.5) / std::max(ns, 1.0))));
  }
  std::vector<double> noise(per_step.size());
  for (double& e : noise) {
    const auto t0 = clock::now();
    seed = spin(spin_n);
    const auto t1 = clock::now();
    e = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  std::sort(noise.begin(), noise.end());
  std::printf("step_p50_ns %.1f\nstep_p90_ns %.1f\nstep_p999_ns %.1f\nstep_max_ns %.1f\nstep_mean_ns %.1f\n"
              "clock_overhead_ns %.1f\nsamples %zu\nchecksum %.9f\nnoise_p50_ns %.1f\nnoise_p90_ns %.1f\n"
              "noise_p999_ns %.1f\n",
              at(0.5), at(0.9), at(0.999), per_step.back(), total / static_cast<double>(inputs.size()),
              empty[empty.size() / 2], inputs.size(), checksum / static_cast<double>(inputs.size()),
              at_of(noise, 0.5), at_of(noise, 0.9), at_of(noise, 0.999));
  return 0;
}
