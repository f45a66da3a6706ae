#pragma once
// numpy <-> Eigen helpers shared by every binding file: shapes are checked and reported as
// mccd::InvalidInputError (Python ValueError) naming the argument, never an abort.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "mccd/core/errors.hpp"
#include "mccd/core/types.hpp"
#include "str_enum.hpp"

namespace mccd::py_conv {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
/// Indices arrive as int64 (numpy's default) and are range-checked into int: an int32 forcecast
/// would wrap 2**32 + 2 to 2 silently.
using IndexArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

inline std::string shape_str(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// Throws InvalidInputError(BadShape) at `what` unless `ok`; the message gives the expected and the
/// actual shape.
inline void require_shape(bool ok, const py::array& a, const std::string& what, const std::string& expected) {
  require(ok, ErrorCode::BadShape, what + " must have shape " + expected + ", got " + shape_str(a), at(what));
}

/// Throws InvalidInputError(NotFinite) at `what` unless every value of `a` is finite; the location
/// is the row (`row_name`: the point of an (N, 2) array, the vertex of a triangle, the row of a matrix).
inline void require_finite(const Array& a, const std::string& what, const char* row_name = "point") {
  const double* p = a.data();
  const py::ssize_t row = a.ndim() >= 2 ? a.size() / std::max<py::ssize_t>(a.shape(0), 1) : 1;
  for (py::ssize_t i = 0; i < a.size(); ++i)
    require(std::isfinite(p[i]), ErrorCode::NotFinite,
            what + ": " + row_name + " " + std::to_string(i / row) + " is not finite (" + std::to_string(p[i]) + ")",
            at(what, static_cast<int>(i / row)));
}

/// (3, 2) -> Triangle (finite).
inline Triangle to_triangle(const Array& a, const char* what) {
  require_shape(a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 2, a, what, "(3, 2)");
  require_finite(a, what, "vertex");
  auto v = a.unchecked<2>();
  return {Vec2(v(0, 0), v(0, 1)), Vec2(v(1, 0), v(1, 1)), Vec2(v(2, 0), v(2, 1))};
}

/// (m, 3, 2) -> 3m points; m must equal `clusters` when clusters >= 0.
inline std::vector<Vec2> to_configuration(const Array& a, const char* what, py::ssize_t clusters) {
  require_shape(a.ndim() == 3 && a.shape(1) == 3 && a.shape(2) == 2 && (clusters < 0 || a.shape(0) == clusters), a,
                what, "(" + (clusters < 0 ? std::string("m") : std::to_string(clusters)) + ", 3, 2)");
  const double* p = a.data();
  std::vector<Vec2> out(static_cast<std::size_t>(a.shape(0) * 3));
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = Vec2(p[2 * i], p[2 * i + 1]);
    require(out[i].allFinite(), ErrorCode::NotFinite, std::string(what) + ": a coordinate is not finite",
            at(what, static_cast<int>(i)).with_cluster(static_cast<int>(i / 3)).with_uav(static_cast<int>(i % 3)));
  }
  return out;
}

/// (K, m, 3, 2) -> K configurations of 3m points each (K >= 1, finite).
inline std::vector<std::vector<Vec2>> to_waypoint_list(const Array& a, const char* what) {
  require_shape(a.ndim() == 4 && a.shape(0) >= 1 && a.shape(1) >= 1 && a.shape(2) == 3 && a.shape(3) == 2, a, what,
                "(K, m, 3, 2) with K, m >= 1");
  const double* p = a.data();
  const std::size_t per = static_cast<std::size_t>(a.shape(1) * 3);
  std::vector<std::vector<Vec2>> out(static_cast<std::size_t>(a.shape(0)), std::vector<Vec2>(per));
  for (std::size_t k = 0; k < out.size(); ++k)
    for (std::size_t i = 0; i < per; ++i, p += 2) {
      out[k][i] = Vec2(p[0], p[1]);
      require(out[k][i].allFinite(), ErrorCode::NotFinite, std::string(what) + ": a coordinate is not finite",
              at(what, static_cast<int>(k)).with_cluster(static_cast<int>(i / 3)).with_uav(static_cast<int>(i % 3)));
    }
  return out;
}

/// (N, 2) -> row-major map over the numpy buffer (no copy); finite unless `check_finite` is off
/// (for a callee that reports a non-finite value with a better location itself).
inline Eigen::Map<const PointsRM> to_points(const Array& a, const char* what, bool check_finite = true) {
  require_shape(a.ndim() == 2 && a.shape(1) == 2, a, what, "(N, 2)");
  if (check_finite) require_finite(a, what);
  return Eigen::Map<const PointsRM>(a.data(), a.shape(0), 2);
}

/// (K, 3) 0-based indices -> Eigen matrix; an empty array is (0, 3).
inline Eigen::MatrixXi to_index_rows(const IndexArray& a, const std::string& what) {
  if (a.size() == 0) return Eigen::MatrixXi(0, 3);
  require_shape(a.ndim() == 2 && a.shape(1) == 3, a, what, "(K, 3)");
  Eigen::MatrixXi out(a.shape(0), 3);
  const std::int64_t* p = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    require(p[i] >= std::numeric_limits<int>::min() && p[i] <= std::numeric_limits<int>::max(), ErrorCode::OutOfRange,
            what + ": index " + std::to_string(p[i]) + " is out of range", at(what, static_cast<int>(i / 3)));
    out(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) = static_cast<int>(p[i]);
  }
  return out;
}

inline Vec2 to_vec2(const Array& a, const char* what) {
  require_shape(a.ndim() == 1 && a.shape(0) == 2, a, what, "(2,)");
  require_finite(a, what, "coordinate");
  return Vec2(a.at(0), a.at(1));
}

inline Mat2 to_mat2(const Array& a, const char* what) {
  require_shape(a.ndim() == 2 && a.shape(0) == 2 && a.shape(1) == 2, a, what, "(2, 2)");
  require_finite(a, what, "row");
  auto v = a.unchecked<2>();
  Mat2 m;
  m << v(0, 0), v(0, 1), v(1, 0), v(1, 1);
  return m;
}

}  // namespace mccd::py_conv
