// The private extension tyrefric._core: one submodule per C++ area, composed here.
#include <pybind11/pybind11.h>

#include "tyrefric/version.hpp"
#include "bind.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "tyrefric C++ core (private; use the tyrefric package)";
  m.attr("__version__") = tyrefric::kVersionString;
  auto brush = m.def_submodule("brush", "Brush tyre model and its inversion (docs/method.md 5-6)");
  tyrefric::bindings::bind_brush(brush);
  auto magic_formula = m.def_submodule("magic_formula", "Magic Formula tyre, pure lateral slip (Pacejka ch. 4)");
  tyrefric::bindings::bind_magic_formula(magic_formula);
  auto characteristic = m.def_submodule("characteristic", "Tyre characteristic t_app(u): brush or calibrated table");
  tyrefric::bindings::bind_characteristic(characteristic);
  auto can = m.def_submodule("can", "CAN frames, candump logs, DBC decoding");
  tyrefric::bindings::bind_can(can);
  auto estimator = m.def_submodule("estimator", "Configuration and the friction estimator (docs/method.md 2-6)");
  tyrefric::bindings::bind_estimator(estimator);
  auto geometry = m.def_submodule("geometry", "Steering axis, tie rod and moments about the axis (docs/method.md 3)");
  tyrefric::bindings::bind_geometry(geometry);
  auto vehicle = m.def_submodule("vehicle", "Vehicle quantities: steering, velocity, bicycle model, loads (docs/method.md 2)");
  tyrefric::bindings::bind_vehicle(vehicle);
  auto pipeline = m.def_submodule("pipeline", "CAN frames -> supervision -> estimator, as in tyrefric-ecu");
  tyrefric::bindings::bind_pipeline(pipeline);
}
