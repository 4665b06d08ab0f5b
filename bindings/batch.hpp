#pragma once
// The batch loop of the bindings, written once (as manif binds the API its groups share once,
// in python/bindings_lie_group_base.h): equal-length 1-D float64 columns in, one C++ call per
// row without the GIL, the named fields of the per-row result out as one NumPy array each
// (double -> float64, bool -> bool, enums -> uint8). The Python layer broadcasts.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "tyrefric/tyre/brush.hpp"

namespace tyrefric::bindings {

using RowsIn = Eigen::Ref<const Eigen::VectorXd>;

// Throws std::invalid_argument (ValueError) naming the first array and the one that differs.
inline void require_same_length(std::initializer_list<std::pair<const char*, Eigen::Index>> arrays) {
  const auto& first = *arrays.begin();
  for (const auto& [name, size] : arrays) {
    if (size != first.second) {
      throw std::invalid_argument(std::string("array lengths differ: '") + first.first + "' has " +
                                  std::to_string(first.second) + " elements, '" + name + "' has " +
                                  std::to_string(size));
    }
  }
}

// One output array: a member of the per-row result R and the key it gets in the dict.
template <class R, class T>
struct Field {
  const char* name;
  T R::*member;
};
template <class R, class T>
constexpr Field<R, T> field(const char* name, T R::*member) noexcept {
  return {name, member};
}

namespace detail {
template <class T>
using Stored = std::conditional_t<std::is_enum_v<T>, std::uint8_t, T>;
template <class T>
using ColumnOf = Eigen::Matrix<Stored<T>, Eigen::Dynamic, 1>;
}  // namespace detail

// row(i) -> R for i in [0, n), GIL released; returns {field name: array}.
template <class Row, class R, class... T>
pybind11::dict batch(Eigen::Index n, Row&& row, const Field<R, T>&... fields) {
  std::tuple<detail::ColumnOf<T>...> columns{detail::ColumnOf<T>(n)...};
  {
    pybind11::gil_scoped_release release;
    for (Eigen::Index i = 0; i < n; ++i) {
      const R r = row(i);
      std::apply([&](auto&... column) { ((column[i] = static_cast<detail::Stored<T>>(r.*(fields.member))), ...); },
                 columns);
    }
  }
  pybind11::dict out;
  std::apply([&](auto&... column) { ((out[fields.name] = column), ...); }, columns);
  return out;
}

// The tyre inversion over columns, shared by the brush and the calibrated characteristic:
// invert(fy, mz, fz, a, fx, sigma, limits) -> tyre::BrushInversionResult for each row.
template <class Invert>
pybind11::dict inversion_batch(Invert&& invert, RowsIn fy, RowsIn mz, RowsIn fz, RowsIn a, RowsIn fx, RowsIn sigma_fy,
                               RowsIn sigma_mz, RowsIn sigma_fz, RowsIn sigma_a, double adhesion_min,
                               double adhesion_max, double min_lateral_force) {
  require_same_length({{"fy", fy.size()}, {"mz", mz.size()}, {"fz", fz.size()}, {"a", a.size()}, {"fx", fx.size()},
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
  using R = tyre::BrushInversionResult;
  return batch(
      fy.size(),
      [&](Eigen::Index i) {
        const tyre::InversionSigma sigma{sigma_fy[i], sigma_mz[i], sigma_fz[i], sigma_a[i]};
        return invert(fy[i], mz[i], fz[i], a[i], fx[i], sigma, limits);
      },
      field("adhesion_fraction", &R::adhesion_fraction), field("trail", &R::trail),
      field("transition_point", &R::transition_point), field("mu_potential_mz", &R::mu_potential_mz),
      field("mu_potential_fy", &R::mu_potential_fy), field("mu_used", &R::mu_used),
      field("mu_available", &R::mu_available), field("mu_potential_std", &R::mu_potential_std),
      field("regime", &R::regime));
}

}  // namespace tyrefric::bindings
