#pragma once
// Pieces shared by the planner bindings (grid A* in planning.cpp, OMPL in ompl.cpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/typing.h>

#include "mccd/planning/plan_result.hpp"
#include "progress.hpp"

namespace mccd {

namespace py = pybind11;

/// The planners' progress argument: progress(stats) -> bool | None, False stops the run.
using PlannerProgress = py_progress::Callback<py::typing::Optional<bool>(const PlanStats&)>;

/// (K, m, 3, 2) array of K joint configurations of 3m leaders each.
inline py::array_t<double> configurations_array(const std::vector<std::vector<Vec2>>& configs, int clusters) {
  py::array_t<double> out(
      {static_cast<py::ssize_t>(configs.size()), static_cast<py::ssize_t>(clusters), py::ssize_t{3}, py::ssize_t{2}});
  double* p = out.mutable_data();
  for (const auto& cfg : configs)
    for (const Vec2& v : cfg) {
      *p++ = v.x();
      *p++ = v.y();
    }
  return out;
}

/// (K, m, 3, 2) array of a result's waypoints.
inline py::array_t<double> waypoints_array(const PlanResult& r, int clusters) {
  return configurations_array(r.waypoints, clusters);
}

/// (n, 2) array of (time_s, cost) samples.
inline py::array_t<double> cost_trace_array(const PlanResult& r) {
  py::array_t<double> out({static_cast<py::ssize_t>(r.cost_trace.size()), py::ssize_t{2}});
  double* p = out.mutable_data();
  for (const CostSample& c : r.cost_trace) {
    *p++ = c.time_s;
    *p++ = c.cost;
  }
  return out;
}

/// A planner ProgressCallback from the Python argument (see progress.hpp). Installed even without a
/// callable, so that Ctrl-C still stops the run. It refers to the callable (which must outlive the
/// run) instead of holding a reference count: the planners copy the callback with the GIL released.
inline ProgressCallback planner_progress(const PlannerProgress& progress) {
  const py::object* callback = &progress.checked();
  return [callback](const PlanStats& stats) { return py_progress::keep_going(*callback, stats); };
}

}  // namespace mccd
