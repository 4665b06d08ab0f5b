// Python bindings of tyre/brush: batch functions over 1-D contiguous float64 arrays of
// equal length (the Python layer broadcasts); the loop runs in C++ without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "batch.hpp"
#include "bind.hpp"
#include "tyrefric/tyre/brush.hpp"

namespace py = pybind11;
using Eigen::Index;
using Eigen::VectorXd;

namespace tyrefric::bindings {
namespace {

py::dict forward_batch(RowsIn mu, RowsIn fz, RowsIn a, RowsIn alpha, RowsIn c_alpha) {
  require_same_length({{"mu", mu.size()}, {"fz", fz.size()}, {"a", a.size()}, {"alpha", alpha.size()},
                       {"cornering_stiffness", c_alpha.size()}});
  using R = tyre::BrushForwardResult;
  return batch(
      mu.size(), [&](Index i) { return tyre::brush_forward(mu[i], fz[i], a[i], alpha[i], c_alpha[i]); },
      field("fy", &R::fy), field("mz", &R::mz), field("trail", &R::trail),
      field("adhesion_fraction", &R::adhesion_fraction), field("transition_point", &R::transition_point),
      field("regime", &R::regime));
}

py::dict invert_batch(RowsIn fy, RowsIn mz, RowsIn fz, RowsIn a, RowsIn fx, RowsIn sigma_fy, RowsIn sigma_mz,
                      RowsIn sigma_fz, RowsIn sigma_a, double adhesion_min, double adhesion_max,
                      double min_lateral_force) {
  return inversion_batch([](auto&&... args) { return tyre::brush_invert(args...); }, fy, mz, fz, a, fx, sigma_fy,
                         sigma_mz, sigma_fz, sigma_a, adhesion_min, adhesion_max, min_lateral_force);
}

template <typename F>
VectorXd map_unary(RowsIn x, F f) {
  VectorXd out(x.size());
  py::gil_scoped_release release;
  for (Index i = 0; i < x.size(); ++i) out[i] = f(x[i]);
  return out;
}

}  // namespace

void bind_brush(py::module_& m) {
  py::enum_<tyre::BrushRegime>(m, "BrushRegime")
      .value("invalid_input", tyre::BrushRegime::invalid_input)
      .value("full_adhesion", tyre::BrushRegime::full_adhesion)
      .value("partial_sliding", tyre::BrushRegime::partial_sliding)
      .value("full_sliding", tyre::BrushRegime::full_sliding)
      .value("inconsistent_sign", tyre::BrushRegime::inconsistent_sign)
      .value("trail_above_adhesion_limit", tyre::BrushRegime::trail_above_adhesion_limit);
  m.def("forward_batch", &forward_batch, py::arg("mu"), py::arg("fz"), py::arg("a"), py::arg("alpha"),
        py::arg("cornering_stiffness"), "Brush forward model over equal-length float64 arrays.");
  m.def("invert_batch", &invert_batch, py::arg("fy"), py::arg("mz"), py::arg("fz"), py::arg("a"),
        py::arg("fx"), py::arg("sigma_fy"), py::arg("sigma_mz"), py::arg("sigma_fz"), py::arg("sigma_a"),
        py::arg("adhesion_min"), py::arg("adhesion_max"), py::arg("min_lateral_force"),
        "Brush inversion over equal-length float64 arrays.");
  m.def("adhesion_from_trail_batch",
        [](RowsIn x) { return map_unary(x, [](double v) { return tyre::adhesion_from_trail(v); }); },
        py::arg("trail_over_a"));
  m.def("trail_over_length_batch",
        [](RowsIn x) { return map_unary(x, [](double v) { return tyre::trail_over_length_from_adhesion(v); }); },
        py::arg("adhesion_fraction"));
  m.def("sensitivity_batch", [](RowsIn lambda) {
    using R = tyre::BrushSensitivity;
    return batch(lambda.size(), [&](Index i) { return tyre::brush_sensitivity(lambda[i]); },
                 field("d_fy_over_fz_d_mu", &R::d_fy_over_fz_d_mu), field("d_mz_over_afz_d_mu", &R::d_mz_over_afz_d_mu));
  }, py::arg("adhesion_fraction"));
}

}  // namespace tyrefric::bindings
