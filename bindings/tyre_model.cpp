// Python bindings of tyre/magic_formula and tyre/characteristic: batch evaluation over
// 1-D contiguous float64 arrays of equal length (the Python layer broadcasts); the loops
// run in C++ without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "batch.hpp"
#include "bind.hpp"
#include "tyrefric/tyre/characteristic.hpp"
#include "tyrefric/tyre/magic_formula.hpp"

namespace py = pybind11;
using Eigen::Index;
using Eigen::VectorXd;

namespace tyrefric::bindings {
namespace {

py::dict mf_evaluate(const tyre::MagicFormulaTyre& tyre, RowsIn alpha, RowsIn fz, RowsIn scaling) {
  require_same_length({{"alpha", alpha.size()}, {"fz", fz.size()}, {"friction_scaling", scaling.size()}});
  using R = decltype(tyre.evaluate(0.0, 0.0, 0.0));
  return batch(
      alpha.size(), [&](Index i) { return tyre.evaluate(alpha[i], fz[i], scaling[i]); }, field("fy", &R::fy),
      field("mz", &R::mz), field("pneumatic_trail", &R::pneumatic_trail), field("residual_torque", &R::residual_torque),
      field("apparent_trail", &R::apparent_trail), field("mu", &R::mu), field("valid", &R::valid));
}

py::dict coefficients_dict(const tyre::MagicFormulaCoefficients& c) {
  py::dict d;
  d["FITTYP"] = (c.version == tyre::MagicFormulaVersion::mf61) ? 61 : 6;
  d["FNOMIN"] = c.fnomin, d["UNLOADED_RADIUS"] = c.unloaded_radius;
  d["PCY1"] = c.pcy1, d["PDY1"] = c.pdy1, d["PDY2"] = c.pdy2, d["PEY1"] = c.pey1, d["PEY2"] = c.pey2;
  d["PEY3"] = c.pey3, d["PKY1"] = c.pky1, d["PKY2"] = c.pky2, d["PKY4"] = c.pky4, d["PHY1"] = c.phy1;
  d["PHY2"] = c.phy2, d["PVY1"] = c.pvy1, d["PVY2"] = c.pvy2, d["QBZ1"] = c.qbz1, d["QBZ2"] = c.qbz2;
  d["QBZ3"] = c.qbz3, d["QBZ9"] = c.qbz9, d["QBZ10"] = c.qbz10, d["QCZ1"] = c.qcz1, d["QDZ1"] = c.qdz1;
  d["QDZ2"] = c.qdz2, d["QDZ6"] = c.qdz6, d["QDZ7"] = c.qdz7, d["QEZ1"] = c.qez1, d["QEZ2"] = c.qez2;
  d["QEZ3"] = c.qez3, d["QEZ4"] = c.qez4, d["QHZ1"] = c.qhz1, d["QHZ2"] = c.qhz2, d["LFZO"] = c.lfzo;
  d["LCY"] = c.lcy, d["LMUY"] = c.lmuy, d["LEY"] = c.ley, d["LKY"] = c.lky, d["LHY"] = c.lhy;
  d["LVY"] = c.lvy, d["LTR"] = c.ltr, d["LRES"] = c.lres;
  d["PTY1"] = c.pty1, d["PTY2"] = c.pty2, d["LSGAL"] = c.lsgal;
  d["TYRESIDE"] = c.measured_side == tyre::TyreSide::left ? "LEFT" : "RIGHT";
  return d;
}

py::dict characteristic_invert(const tyre::TyreCharacteristic& ch, RowsIn fy, RowsIn mz, RowsIn fz, RowsIn a,
                               RowsIn fx, RowsIn sigma_fy, RowsIn sigma_mz, RowsIn sigma_fz, RowsIn sigma_a,
                               double adhesion_min, double adhesion_max, double min_lateral_force) {
  return inversion_batch([&ch](auto&&... args) { return ch.invert(args...); }, fy, mz, fz, a, fx, sigma_fy, sigma_mz,
                         sigma_fz, sigma_a, adhesion_min, adhesion_max, min_lateral_force);
}

}  // namespace

void bind_magic_formula(py::module_& m) {
  py::class_<tyre::MagicFormulaTyre>(m, "MagicFormulaTyre")
      .def_static("from_tir_file", &tyre::MagicFormulaTyre::from_tir_file, py::arg("path"))
      .def_static("from_tir_text", &tyre::MagicFormulaTyre::from_tir_text, py::arg("text"), py::arg("source"))
      .def("coefficients", [](const tyre::MagicFormulaTyre& t) { return coefficients_dict(t.coefficients()); })
      .def("evaluate_batch", &mf_evaluate, py::arg("alpha"), py::arg("fz"), py::arg("friction_scaling"),
           "Pure lateral Fy, Mz, trails and truth mu over equal-length float64 arrays (docs/method.md 0 signs).")
      .def("friction_coefficient", &tyre::MagicFormulaTyre::friction_coefficient, py::arg("fz"),
           py::arg("friction_scaling") = 1.0)
      .def(
          "mounted_on",
          [](const tyre::MagicFormulaTyre& t, const std::string& side) {
            if (side != "left" && side != "right") {
              throw std::invalid_argument("side = '" + side + "': expected 'left' or 'right'");
            }
            return t.mounted_on(side == "left" ? tyre::TyreSide::left : tyre::TyreSide::right);
          },
          py::arg("side"), "The tyre mounted on `side` ('left'/'right'): itself or its mirror image (TYRESIDE).");
}

void bind_characteristic(py::module_& m) {
  py::class_<tyre::CharacteristicCurve>(m, "CharacteristicCurve")
      .def(py::init([](double load, double mu, int fy_sign, std::vector<double> u, std::vector<double> t,
                       std::vector<double> alpha) {
             return tyre::CharacteristicCurve{load, mu, fy_sign, std::move(u), std::move(t), std::move(alpha)};
           }),
           py::arg("load"), py::arg("mu"), py::arg("fy_sign"), py::arg("utilisation"), py::arg("apparent_trail"),
           py::arg("slip_angle") = std::vector<double>{})
      .def_readonly("load", &tyre::CharacteristicCurve::load)
      .def_readonly("mu", &tyre::CharacteristicCurve::mu)
      .def_readonly("fy_sign", &tyre::CharacteristicCurve::fy_sign)
      .def_readonly("utilisation", &tyre::CharacteristicCurve::utilisation)
      .def_readonly("apparent_trail", &tyre::CharacteristicCurve::apparent_trail)
      .def_readonly("slip_angle", &tyre::CharacteristicCurve::slip_angle);
  py::class_<tyre::TyreCharacteristic>(m, "TyreCharacteristic")
      .def_static("brush", &tyre::TyreCharacteristic::brush)
      .def_static("table",
                  [](const std::vector<tyre::CharacteristicCurve>& curves, const std::string& name, double min_slope,
                     double required_load_min, double required_load_max) {
                    tyre::CharacteristicTableData data;
                    data.name = name, data.curves = curves, data.min_slope = min_slope;
                    data.required_load_min = required_load_min, data.required_load_max = required_load_max;
                    return tyre::TyreCharacteristic::table(data);
                  },
                  py::arg("curves"), py::arg("name"), py::arg("min_slope") = 1e-4,
                  py::arg("required_load_min") = 0.0, py::arg("required_load_max") = 0.0)
      .def_property_readonly("kind", [](const tyre::TyreCharacteristic& c) {
        return c.kind() == tyre::TyreCharacteristic::Kind::brush ? "brush" : "table";
      })
      .def("max_mu_points", &tyre::TyreCharacteristic::max_mu_points)
      .def_property_readonly("has_force_curve", &tyre::TyreCharacteristic::has_force_curve)
      .def("lateral_force_batch",
           [](const tyre::TyreCharacteristic& c, RowsIn alpha, RowsIn fz, RowsIn mu) {
             require_same_length({{"slip_angle", alpha.size()}, {"fz", fz.size()}, {"mu", mu.size()}});
             VectorXd out(alpha.size());
             py::gil_scoped_release release;
             for (Index i = 0; i < alpha.size(); ++i) out[i] = c.lateral_force(alpha[i], fz[i], mu[i]);
             return out;
           },
           py::arg("slip_angle"), py::arg("fz"), py::arg("mu"))
      .def("invert_batch", &characteristic_invert, py::arg("fy"), py::arg("mz"), py::arg("fz"), py::arg("a"),
           py::arg("fx"), py::arg("sigma_fy"), py::arg("sigma_mz"), py::arg("sigma_fz"), py::arg("sigma_a"),
           py::arg("adhesion_min"), py::arg("adhesion_max"), py::arg("min_lateral_force"))
      .def("apparent_trail_batch",
           [](const tyre::TyreCharacteristic& c, RowsIn u, RowsIn fz, RowsIn mu, int fy_sign) {
             require_same_length({{"utilisation", u.size()}, {"fz", fz.size()}, {"mu", mu.size()}});
             VectorXd out(u.size());
             py::gil_scoped_release release;
             for (Index i = 0; i < u.size(); ++i) out[i] = c.apparent_trail(u[i], fz[i], mu[i], fy_sign);
             return out;
           },
           py::arg("utilisation"), py::arg("fz"), py::arg("mu"), py::arg("fy_sign"))
      .def("observable_utilisation",
           [](const tyre::TyreCharacteristic& c, double fz, double mu, int fy_sign) {
             const auto r = c.observable_utilisation(fz, mu, fy_sign);
             return py::make_tuple(r.lo, r.hi);
           },
           py::arg("fz"), py::arg("mu"), py::arg("fy_sign"));
}

}  // namespace tyrefric::bindings
