// Python bindings of the vehicle area (docs/method.md 2) for a configured car, as batch functions
// over equal-length float64 arrays (the Python layer broadcasts); loops run without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "batch.hpp"
#include "bind.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/tyre/contact_length.hpp"
#include "tyrefric/vehicle/bicycle_model.hpp"
#include "tyrefric/vehicle/steering.hpp"
#include "tyrefric/vehicle/velocity.hpp"
#include "tyrefric/vehicle/wheel_load.hpp"
#include "tyrefric/vehicle/yaw_acceleration.hpp"

namespace py = pybind11;
using Eigen::Index;
using Eigen::VectorXd;

namespace tyrefric::bindings {
namespace {
using estimator::EstimatorConfig;

vehicle::SteeringModel steering(const EstimatorConfig& c) {
  if (!c.steering.steering_wheel_angles.empty()) return {c.steering.steering_wheel_angles, c.steering.wheel_angles};
  return vehicle::SteeringModel(c.steering.ratio);
}

vehicle::WheelLoadTable load_table(const EstimatorConfig& c) {
  if (c.wheel_load.arm_angles.empty()) {
    throw std::invalid_argument("sensors.wheel_load: this configuration has no arm-angle table");
  }
  return {c.wheel_load.arm_angles, c.wheel_load.loads, c.wheel_load.valid_min, c.wheel_load.valid_max};
}

// Two named outputs per row through the shared batch loop (batch.hpp).
struct Pair {
  double a = 0.0, b = 0.0;
};
template <typename F>
py::dict pair_batch(Index n, const char* a_name, const char* b_name, F f) {
  return batch(
      n,
      [&](Index i) {
        Pair p;
        f(i, p.a, p.b);
        return p;
      },
      field(a_name, &Pair::a), field(b_name, &Pair::b));
}

}  // namespace

void bind_vehicle(py::module_& m) {
  m.def("steering_angle_batch", [](const EstimatorConfig& c, RowsIn swa) {
    const auto s = steering(c);
    using R = decltype(s.wheel_angle(0.0));
    return batch(swa.size(), [&](Index i) { return s.wheel_angle(swa[i]); }, field("wheel_angle", &R::wheel_angle),
                 field("out_of_range", &R::out_of_range));
  }, py::arg("config"), py::arg("steering_wheel_angle"));
  m.def("steering_wheel_angle_batch", [](const EstimatorConfig& c, RowsIn delta) {
    const auto s = steering(c);
    VectorXd swa(delta.size());
    py::gil_scoped_release release;
    for (Index i = 0; i < delta.size(); ++i) swa[i] = s.steering_wheel_angle(delta[i]).wheel_angle;
    return swa;
  }, py::arg("config"), py::arg("wheel_angle"));

  m.def("cg_velocity_batch", [](const EstimatorConfig& c, RowsIn vx, RowsIn vy, RowsIn r) {
    require_same_length({{"vx_sensor", vx.size()}, {"vy_sensor", vy.size()}, {"yaw_rate", r.size()}});
    return pair_batch(vx.size(), "vx", "vy", [&](Index i, double& a, double& b) {
      const auto v = vehicle::cg_velocity(vx[i], vy[i], r[i], c.optical_sensor_position);
      a = v.vx, b = v.vy;
    });
  }, py::arg("config"), py::arg("vx_sensor"), py::arg("vy_sensor"), py::arg("yaw_rate"));
  m.def("sensor_velocity_batch", [](const EstimatorConfig& c, RowsIn vx, RowsIn vy, RowsIn r) {
    require_same_length({{"vx", vx.size()}, {"vy", vy.size()}, {"yaw_rate", r.size()}});
    return pair_batch(vx.size(), "vx_sensor", "vy_sensor", [&](Index i, double& a, double& b) {
      const auto v = vehicle::sensor_velocity(vx[i], vy[i], r[i], c.optical_sensor_position);
      a = v.vx, b = v.vy;
    });
  }, py::arg("config"), py::arg("vx"), py::arg("vy"), py::arg("yaw_rate"));

  m.def("axle_lateral_forces_batch", [](const EstimatorConfig& c, RowsIn ay, RowsIn rdot, RowsIn delta) {
    require_same_length({{"ay", ay.size()}, {"yaw_acceleration", rdot.size()}, {"steering_angle", delta.size()}});
    return pair_batch(ay.size(), "fy_front", "fy_rear", [&](Index i, double& a, double& b) {
      const auto f = vehicle::axle_lateral_forces(c.vehicle, ay[i], rdot[i], delta[i]);
      a = f.front, b = f.rear;
    });
  }, py::arg("config"), py::arg("ay"), py::arg("yaw_acceleration"), py::arg("steering_angle"));

  m.def("slip_angles_batch", [](const EstimatorConfig& c, RowsIn vx, RowsIn vy, RowsIn r, RowsIn delta) {
    require_same_length({{"vx", vx.size()}, {"vy", vy.size()}, {"yaw_rate", r.size()}, {"steering_angle", delta.size()}});
    using R = decltype(vehicle::slip_angles(c.vehicle, 0.0, 0.0, 0.0, 0.0));
    return batch(
        vx.size(), [&](Index i) { return vehicle::slip_angles(c.vehicle, vx[i], vy[i], r[i], delta[i]); },
        field("sideslip_angle", &R::sideslip), field("slip_angle_front", &R::front), field("slip_angle_rear", &R::rear));
  }, py::arg("config"), py::arg("vx"), py::arg("vy"), py::arg("yaw_rate"), py::arg("steering_angle"));

  m.def("split_by_load_batch", [](RowsIn fy, RowsIn fz_l, RowsIn fz_r) {
    require_same_length({{"fy_front", fy.size()}, {"fz_fl", fz_l.size()}, {"fz_fr", fz_r.size()}});
    return pair_batch(fy.size(), "fy_fl", "fy_fr", [&](Index i, double& a, double& b) {
      const auto s = vehicle::split_by_load(fy[i], fz_l[i], fz_r[i]);
      a = s.left, b = s.right;
    });
  }, py::arg("fy_front"), py::arg("fz_fl"), py::arg("fz_fr"));

  m.def("wheel_load_batch", [](const EstimatorConfig& c, RowsIn arm) {
    const auto t = load_table(c);
    using R = vehicle::WheelLoad;
    return batch(arm.size(), [&](Index i) { return t.load(arm[i]); }, field("fz", &R::fz),
                 field("out_of_range", &R::out_of_range));
  }, py::arg("config"), py::arg("arm_angle"));
  m.def("arm_angle_from_wheel_load_batch", [](const EstimatorConfig& c, RowsIn fz) {
    const auto t = load_table(c);
    VectorXd arm(fz.size());
    py::gil_scoped_release release;
    for (Index i = 0; i < fz.size(); ++i) arm[i] = t.arm_angle(fz[i]);
    return arm;
  }, py::arg("config"), py::arg("fz"));
  m.def("load_transfer_wheel_loads_batch", [](const EstimatorConfig& c, RowsIn ay) {
    return pair_batch(ay.size(), "fz_fl", "fz_fr", [&](Index i, double& a, double& b) {
      const auto f = vehicle::load_transfer_wheel_loads(c.vehicle, ay[i]);
      a = f.left, b = f.right;
    });
  }, py::arg("config"), py::arg("ay"));

  m.def("yaw_acceleration_batch", [](const EstimatorConfig& c, RowsIn t, RowsIn r) {
    require_same_length({{"t", t.size()}, {"yaw_rate", r.size()}});
    vehicle::YawAccelerationFilter f(c.estimator.yaw_acceleration_cutoff_hz, c.estimator.signal_timeout_s);
    VectorXd out(t.size());
    py::gil_scoped_release release;
    for (Index i = 0; i < t.size(); ++i) out[i] = f.update(t[i], r[i]);
    return out;
  }, py::arg("config"), py::arg("t"), py::arg("yaw_rate"));

  m.def("half_contact_length_batch", [](const EstimatorConfig& c, RowsIn fz) {
    const bool effective = c.tyre.half_length_source == tyre::HalfLengthSource::effective_trail;
    const tyre::ContactLength length(c.tyre.half_length_source, effective ? *c.tyre.zero_slip_trail : c.tyre.footprint);
    using R = decltype(length.half_length(0.0));
    return batch(fz.size(), [&](Index i) { return length.half_length(fz[i]); }, field("half_length", &R::value),
                 field("extrapolated", &R::extrapolated));
  }, py::arg("config"), py::arg("fz"));
}

}  // namespace tyrefric::bindings
