// The OMPL planner (docs/planning.md#ompl-planners): bound in every build; without OMPL plan_ompl raises
// NotAvailableError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "conversions.hpp"
#include "mccd/planning/ompl_planner.hpp"
#include "planner_bindings.hpp"
#include "str_enum.hpp"

namespace py = pybind11;
using namespace mccd;
using py_conv::Array;

void bind_ompl(py::module_& m) {
  py_enum::bind<OmplPlanner>(m, "OmplPlanner", "The OMPL planners; 'ompl-<name>' on the command line.");
  py_enum::bind<OmplSampler>(m, "OmplSampler", "How the OMPL planners draw states (OmplSettings.sampler).");
  m.def("is_anytime", &is_anytime, py::arg("planner"),
        "True for planners that keep improving their plan until the budget ends; RRT-Connect stops at its first "
        "plan (and is simplified by default), so its result depends on the budget.");

  const OmplSettings defaults;
  py::class_<OmplSettings>(m, "OmplSettings",
                           "Settings of one OMPL run. Fields may be set after construction; plan_ompl validates them.")
      .def(py::init([](OmplPlanner planner, double time_limit_s, std::int64_t seed, std::optional<bool> simplify,
                       double optimality_tolerance, double max_memory_mb, double range, OmplSampler sampler) {
             OmplSettings s;
             s.planner = planner;
             s.time_limit_s = time_limit_s;
             s.seed = seed;
             s.simplify = simplify;
             s.optimality_tolerance = optimality_tolerance;
             s.max_memory_mb = max_memory_mb;
             s.range = range;
             s.sampler = sampler;
             s.validate();
             return s;
           }),
           py_enum::arg("planner", defaults.planner), py::arg("time_limit_s") = defaults.time_limit_s,
           py::arg("seed") = defaults.seed, py::arg("simplify") = defaults.simplify,
           py::arg("optimality_tolerance") = defaults.optimality_tolerance,
           py::arg("max_memory_mb") = defaults.max_memory_mb, py::arg("range") = defaults.range,
           py_enum::arg("sampler", defaults.sampler), "Raises InvalidInputError naming the field that breaks a rule.")
      .def_readwrite("planner", &OmplSettings::planner)
      .def_readwrite("time_limit_s", &OmplSettings::time_limit_s, "wall-clock budget of the whole call (s)")
      .def_readwrite("seed", &OmplSettings::seed, "ompl::RNG seed in [1, 2^32 - 1]; repeatable in a fresh process")
      .def_readwrite("simplify", &OmplSettings::simplify,
                     "OMPL path simplification after planning; None: only for planners that are not anytime")
      .def_readwrite("optimality_tolerance", &OmplSettings::optimality_tolerance,
                     "stop once the cost is within this fraction of ||goal - start|| (0: the whole budget)")
      .def_readwrite("max_memory_mb", &OmplSettings::max_memory_mb, "limit on the growth of the process's RSS (MB)")
      .def_readwrite("range", &OmplSettings::range, "longest tree edge of the RRT family (0: OMPL's default)")
      .def_readwrite("sampler", &OmplSettings::sampler,
                     "state sampler: 'deformation' (each cluster a deformed copy of its triangle within the "
                     "deformation bound) or 'uniform' (every coordinate uniform in the airspace)")
      .def_property_readonly("simplifies", &OmplSettings::simplifies, "whether this run simplifies its path")
      .def("validate", &OmplSettings::validate, "Raises InvalidInputError naming the field that breaks a rule.");

  m.def(
      "simplify_path_ompl",
      [](const StepChecker& checker, const Array& waypoints, double time_limit_s, std::int64_t seed) {
        const auto w = py_conv::to_waypoint_list(waypoints, "waypoints");
        std::vector<std::vector<Vec2>> out;
        {
          py::gil_scoped_release release;
          out = simplify_path_ompl(checker, w, time_limit_s, seed);
        }
        return configurations_array(out, checker.num_clusters());
      },
      py::arg("checker"), py::arg("waypoints"), py::arg("time_limit_s") = 1.0, py::arg("seed") = 1,
      "OMPL's PathSimplifier with the certified motion validator on a certified path (K, m, 3, 2), for up to "
      "time_limit_s: the refinement's baseline. Every step of the result is certified; never longer than the input.");
  m.def(
      "sample_ompl_states",
      [](const StepChecker& checker, const Array& start, const Array& goal, OmplSampler sampler, int count,
         std::int64_t seed) {
        const auto s = py_conv::to_configuration(start, "start", checker.num_clusters());
        const auto g = py_conv::to_configuration(goal, "goal", checker.num_clusters());
        std::vector<std::vector<Vec2>> states;
        {
          py::gil_scoped_release release;
          states = sample_ompl_states(checker, s, g, sampler, count, seed);
        }
        return configurations_array(states, checker.num_clusters());
      },
      py::arg("checker"), py::arg("start"), py::arg("goal"), py_enum::arg("sampler", OmplSampler::Deformation),
      py::arg("count") = 1000, py::arg("seed") = 1,
      "(count, m, 3, 2) states drawn by the OMPL runs' state sampler ('deformation' or 'uniform') with this seed: "
      "what the planners see (repeatable in a fresh process, as a run). Raises NotAvailableError in a build without "
      "OMPL.");
  m.def(
      "plan_ompl",
      [](const StepChecker& checker, const Array& start, const Array& goal, const OmplSettings& settings,
         const PlannerProgress& progress) {
        const auto s = py_conv::to_configuration(start, "start", checker.num_clusters());
        const auto g = py_conv::to_configuration(goal, "goal", checker.num_clusters());
        const ProgressCallback callback = planner_progress(progress);
        py::gil_scoped_release release;
        return plan_ompl(checker, s, g, settings, callback);
      },
      py::arg("checker"), py::arg("start"), py::arg("goal"), py::arg_v("settings", OmplSettings{}, "OmplSettings()"),
      py::arg("progress") = py::none(),
      "OMPL planner in the joint leader space R^(6m) with the certified checks and the P44 cost "
      "(docs/planning.md#ompl-planners). Releases the GIL; progress(stats) about every 0.25 s, False stops. Raises "
      "NotAvailableError in a build without OMPL.");
}
