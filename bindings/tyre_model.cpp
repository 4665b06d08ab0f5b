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

#include "bind.hpp"
#include "tyrefric/tyre/characteristic.hpp"
#include "tyrefric/tyre/magic_formula.hpp"

namespace py = pybind11;
using Eigen::Index;
using Eigen::VectorXd;
using RowsIn = Eigen::Ref<const VectorXd>;
using RegimeVector = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>;
using BoolVector = Eigen::Matrix<bool, Eigen::Dynamic, 1>;

namespace tyrefric::bindings {
namespace {

void same_length(std::initializer_list<std::pair<const char*, Index>> arrays) {
  const auto& first = *arrays.begin();
  for (const auto& [name, size] : arrays) {
    if (size != first.second) {
      throw std::invalid_argument(std::string("array lengths differ: '") + first.first + "' has " +
                                  std::to_string(first.second) + " elements, '" + name + "' has " +
                                  std::to_string(size));
    }
  }
}

py::dict mf_evaluate(const tyre::MagicFormulaTyre& tyre, RowsIn alpha, RowsIn fz, RowsIn scaling) {
  same_length({{"alpha", alpha.size()}, {"fz", fz.size()}, {"friction_scaling", scaling.size()}});
  const Index n = alpha.size();
  VectorXd fy(n), mz(n), trail(n), mzr(n), t_app(n), mu(n);
  BoolVector valid(n);
  {
    py::gil_scoped_release release;
    for (Index i = 0; i < n; ++i) {
      const auto r = tyre.evaluate(alpha[i], fz[i], scaling[i]);
      fy[i] = r.fy, mz[i] = r.mz, trail[i] = r.pneumatic_trail, mzr[i] = r.residual_torque;
      t_app[i] = r.apparent_trail, mu[i] = r.mu, valid[i] = r.valid;
    }
  }
  py::dict out;
  out["fy"] = fy, out["mz"] = mz, out["pneumatic_trail"] = trail, out["residual_torque"] = mzr;
  out["apparent_trail"] = t_app, out["mu"] = mu, out["valid"] = valid;
  return out;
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
  same_length({{"fy", fy.size()}, {"mz", mz.size()}, {"fz", fz.size()}, {"a", a.size()}, {"fx", fx.size()},
               {"sigma.fy", sigma_fy.size()}, {"sigma.mz", sigma_mz.size()}, {"sigma.fz", sigma_fz.size()},
               {"sigma.a", sigma_a.size()}});
  if (!(adhesion_min >= 0.0 && adhesion_min < adhesion_max && adhesion_max <= 1.0)) {
    throw std::invalid_argument("adhesion limits: expected 0 <= adhesion_min < adhesion_max <= 1, got " +
                                std::to_string(adhesion_min) + " and " + std::to_string(adhesion_max));
  }
  if (!(min_lateral_force >= 0.0)) {
    throw std::invalid_argument("min_lateral_force: expected >= 0 N, got " + std::to_string(min_lateral_force));
  }
  const tyre::InversionLimits limits{adhesion_min, adhesion_max, min_lateral_force};
  const Index n = fy.size();
  VectorXd lambda(n), trail(n), xt(n), mu_mz(n), mu_fy(n), mu_used(n), mu_avail(n), mu_std(n);
  RegimeVector regime(n);
  {
    py::gil_scoped_release release;
    for (Index i = 0; i < n; ++i) {
      const tyre::InversionSigma sigma{sigma_fy[i], sigma_mz[i], sigma_fz[i], sigma_a[i]};
      const auto r = ch.invert(fy[i], mz[i], fz[i], a[i], fx[i], sigma, limits);
      lambda[i] = r.adhesion_fraction, trail[i] = r.trail, xt[i] = r.transition_point;
      mu_mz[i] = r.mu_potential_mz, mu_fy[i] = r.mu_potential_fy, mu_used[i] = r.mu_used;
      mu_avail[i] = r.mu_available, mu_std[i] = r.mu_potential_std;
      regime[i] = static_cast<std::uint8_t>(r.regime);
    }
  }
  py::dict out;
  out["adhesion_fraction"] = lambda, out["trail"] = trail, out["transition_point"] = xt;
  out["mu_potential_mz"] = mu_mz, out["mu_potential_fy"] = mu_fy, out["mu_used"] = mu_used;
  out["mu_available"] = mu_avail, out["mu_potential_std"] = mu_std, out["regime"] = regime;
  return out;
}

}  // namespace

void bind_magic_formula(py::module_& m) {
  py::class_<tyre::MagicFormulaTyre>(m, "MagicFormulaTyre")
      .def_static("from_tir_file", &tyre::MagicFormulaTyre::from_tir_file, py::arg("path"))
      .def_static("from_tir_text", &tyre::MagicFormulaTyre::from_tir_text, py::arg("text"), py::arg("source"))
      .def("coefficients", [](const tyre::MagicFormulaTyre& t) { return coefficients_dict(t.coefficients()); })
      .def("evaluate_batch", &mf_evaluate, py::arg("alpha"), py::arg("fz"), py::arg("friction_scaling"),
           "Pure lateral Fy, Mz, trails and truth mu over equal-length float64 arrays (METHOD.md 0 signs).")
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
      .def(py::init([](double load, double mu, int fy_sign, std::vector<double> u, std::vector<double> t) {
             return tyre::CharacteristicCurve{load, mu, fy_sign, std::move(u), std::move(t)};
           }),
           py::arg("load"), py::arg("mu"), py::arg("fy_sign"), py::arg("utilisation"), py::arg("apparent_trail"))
      .def_readonly("load", &tyre::CharacteristicCurve::load)
      .def_readonly("mu", &tyre::CharacteristicCurve::mu)
      .def_readonly("fy_sign", &tyre::CharacteristicCurve::fy_sign)
      .def_readonly("utilisation", &tyre::CharacteristicCurve::utilisation)
      .def_readonly("apparent_trail", &tyre::CharacteristicCurve::apparent_trail);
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
      .def("invert_batch", &characteristic_invert, py::arg("fy"), py::arg("mz"), py::arg("fz"), py::arg("a"),
           py::arg("fx"), py::arg("sigma_fy"), py::arg("sigma_mz"), py::arg("sigma_fz"), py::arg("sigma_a"),
           py::arg("adhesion_min"), py::arg("adhesion_max"), py::arg("min_lateral_force"))
      .def("apparent_trail_batch",
           [](const tyre::TyreCharacteristic& c, RowsIn u, RowsIn fz, RowsIn mu, int fy_sign) {
             same_length({{"utilisation", u.size()}, {"fz", fz.size()}, {"mu", mu.size()}});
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
