#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "conversions.hpp"
#include "mccd/geometry/convex_polygon.hpp"
#include "mccd/geometry/distance.hpp"
#include "mccd/geometry/moving_segment.hpp"

namespace py = pybind11;
using namespace mccd;
using py_conv::Array;

namespace {
std::vector<Vec2> to_vertex_list(const Array& a, const char* what, bool check_finite) {
  auto pts = py_conv::to_points(a, what, check_finite);
  std::vector<Vec2> v(static_cast<std::size_t>(pts.rows()));
  for (Eigen::Index i = 0; i < pts.rows(); ++i) v[static_cast<std::size_t>(i)] = pts.row(i).transpose();
  return v;
}
PointsRM to_array(const std::vector<Vec2>& v) {
  PointsRM out(static_cast<Eigen::Index>(v.size()), 2);
  for (std::size_t i = 0; i < v.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return out;
}
}  // namespace

void bind_geometry(py::module_& m) {
  py::class_<ConvexPolygon>(m, "ConvexPolygon", "A convex polygon normalised to counter-clockwise order.")
      .def(py::init([](const Array& vertices, const std::string& name) {
             return make_convex_polygon(to_vertex_list(vertices, "polygon vertices", false), name);
           }),
           py::arg("vertices"), py::arg("name") = "polygon",
           "Validates (k, 2) vertices given in either order; raises InvalidInputError when not convex, "
           "self-intersecting, collinear, degenerate or not finite.")
      .def_property_readonly(
          "vertices", [](const ConvexPolygon& p) { return to_array(p.vertices); }, "(k, 2) counter-clockwise vertices")
      .def_readonly("lower", &ConvexPolygon::lower, "bounding-box corner (min x, min y)")
      .def_readonly("upper", &ConvexPolygon::upper, "bounding-box corner (max x, max y)")
      .def("__repr__", [](const ConvexPolygon& p) {
        return "<ConvexPolygon with " + std::to_string(p.vertices.size()) + " vertices>";
      });

  m.def(
      "convex_polygon_distance",
      [](const Array& a, const Array& b) {
        const auto va = to_vertex_list(a, "a", true), vb = to_vertex_list(b, "b", true);
        require(!va.empty() && !vb.empty(), ErrorCode::BadShape, "convex_polygon_distance: empty polygon",
                at(va.empty() ? "a" : "b"));
        return convex_polygon_distance(va.data(), static_cast<int>(va.size()), vb.data(), static_cast<int>(vb.size()));
      },
      py::arg("a"), py::arg("b"),
      "Distance between two closed convex polygons given as (k, 2) arrays (0 when they overlap).");
  m.def(
      "moving_segment_clears_origin",
      [](const Array& a0, const Array& da, const Array& b0, const Array& db, double r) {
        const ClearanceCertificate c =
            moving_segment_clears_origin(py_conv::to_vec2(a0, "a0"), py_conv::to_vec2(da, "da"),
                                         py_conv::to_vec2(b0, "b0"), py_conv::to_vec2(db, "db"), r);
        return py::make_tuple(c.holds, c.witness, c.decided);
      },
      py::arg("a0"), py::arg("da"), py::arg("b0"), py::arg("db"), py::arg("r"),
      "Certifies dist(origin, [a0 + beta da, b0 + beta db]) >= r for all beta in [0, 1]; returns (holds, witness_beta, "
      "decided).");
}
