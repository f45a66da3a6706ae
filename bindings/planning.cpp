// Bindings of mccd/planning: grid, settings, statuses, statistics and results shared by every
// planner, the P44 path cost, the optimal grid A* and independence detection (docs/planning.md).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/typing.h>

#include <string>
#include <type_traits>

#include "conversions.hpp"
#include "mccd/planning/exhaustive_search.hpp"
#include "mccd/planning/independence_detection.hpp"
#include "mccd/planning/joint_astar.hpp"
#include "mccd/planning/lower_bound.hpp"
#include "planner_bindings.hpp"
#include "str_enum.hpp"

namespace py = pybind11;
using namespace mccd;
using py_conv::Array;

void bind_planning(py::module_& m) {
  py_enum::bind<PlanStatus>(m, "PlanStatus", "How a planner run ended; a limit or infeasibility is a status.");
  py_enum::bind<CostKind>(m, "CostKind", "What a plan's cost measures: 'joint' (P44) or 'sum' (leaders' own paths).");
  py_enum::bind<HeuristicKind>(m, "HeuristicKind", "The A*'s admissible heuristic.");
  py_enum::bind<DiagnosisReason>(m, "DiagnosisReason", "Why a problem has no plan ('' when not diagnosed).");

  py::class_<Grid>(m, "Grid", "Grid nodes (x0 + i dx, y0 + k dy), 0 <= i < nx, 0 <= k < ny.")
      .def(py::init([](double x0, double y0, double dx, double dy, int nx, int ny) {
             Grid g{x0, y0, dx, dy, nx, ny};
             g.validate();
             return g;
           }),
           py::arg("x0"), py::arg("y0"), py::arg("dx"), py::arg("dy"), py::arg("nx"), py::arg("ny"))
      .def_readonly("x0", &Grid::x0)
      .def_readonly("y0", &Grid::y0)
      .def_readonly("dx", &Grid::dx)
      .def_readonly("dy", &Grid::dy)
      .def_readonly("nx", &Grid::nx)
      .def_readonly("ny", &Grid::ny)
      .def(
          "cell_of",
          [](const Grid& g, const Array& point, const std::string& what) {
            return g.cell_of(py_conv::to_vec2(point, "point"), what, at("point"));
          },
          py::arg("point"), py::arg("what") = "point",
          "(i, k) of the node at point (2,); InvalidInputError NotOnGrid (relative tolerance 1e-9 of the spacing) "
          "or OutsideGrid otherwise.");

  py::list move_counts;
  for (const auto& item : kMoveSets) move_counts.append(item.first);
  m.attr("MOVE_COUNTS") = py::tuple(move_counts);  // the --moves choices: 8, 4

  const PlannerSettings defaults;
  py::class_<PlannerSettings>(m, "PlannerSettings",
                              "Grid A* settings; every acceleration can be switched off. Fields may be set after "
                              "construction; the planners validate them.")
      .def(py::init([](int moves, CostKind cost, HeuristicKind heuristic, double time_limit_s, long long max_expansions,
                       double max_memory_mb, bool operator_decomposition, bool move_cache, bool diagnose,
                       double partial_expansion_window, double suboptimality, bool anytime, bool incumbents,
                       long long incumbent_probe) {
             PlannerSettings s;
             s.moves = parse_move_set(moves);
             s.cost = cost;
             s.heuristic = heuristic;
             s.time_limit_s = time_limit_s;
             s.max_expansions = max_expansions;
             s.max_memory_mb = max_memory_mb;
             s.operator_decomposition = operator_decomposition;
             s.move_cache = move_cache;
             s.diagnose = diagnose;
             s.partial_expansion_window = partial_expansion_window;
             s.suboptimality = suboptimality;
             s.anytime = anytime;
             s.incumbents = incumbents;
             s.incumbent_probe = incumbent_probe;
             s.validate();
             return s;
           }),
           py::arg("moves") = move_count(defaults.moves), py_enum::arg("cost", defaults.cost),
           py_enum::arg("heuristic", defaults.heuristic), py::arg("time_limit_s") = defaults.time_limit_s,
           py::arg("max_expansions") = defaults.max_expansions, py::arg("max_memory_mb") = defaults.max_memory_mb,
           py::arg("operator_decomposition") = defaults.operator_decomposition,
           py::arg("move_cache") = defaults.move_cache, py::arg("diagnose") = defaults.diagnose,
           py::arg("partial_expansion_window") = defaults.partial_expansion_window,
           py::arg("suboptimality") = defaults.suboptimality, py::arg("anytime") = defaults.anytime,
           py::arg("incumbents") = defaults.incumbents, py::arg("incumbent_probe") = defaults.incumbent_probe,
           "moves: 8 or 4; cost: 'joint' (P44) or 'sum'; heuristic: 'euclidean' (P42), 'lattice' or 'max'; "
           "max_expansions -1: no limit. Raises InvalidInputError naming the field that breaks a rule.")
      .def_property(
          "moves", [](const PlannerSettings& s) { return move_count(s.moves); },
          [](PlannerSettings& s, int moves) { s.moves = parse_move_set(moves); }, "8 or 4 moves per leader and step")
      .def_readwrite("cost", &PlannerSettings::cost)
      .def_readwrite("heuristic", &PlannerSettings::heuristic)
      .def_readwrite("time_limit_s", &PlannerSettings::time_limit_s, "wall-clock budget of the search (s)")
      .def_readwrite("max_expansions", &PlannerSettings::max_expansions, "full-node expansions; -1: no limit")
      .def_readwrite("max_memory_mb", &PlannerSettings::max_memory_mb, "planner's own data structures (MB)")
      .def_readwrite("operator_decomposition", &PlannerSettings::operator_decomposition,
                     "assign one cluster's move per intermediate node")
      .def_readwrite("move_cache", &PlannerSettings::move_cache, "cache each cluster's own move validity")
      .def_readwrite("diagnose", &PlannerSettings::diagnose,
                     "run the infeasibility diagnosis (at most a quarter of time_limit_s) first")
      .def_readwrite("partial_expansion_window", &PlannerSettings::partial_expansion_window,
                     "partial expansion window in units of min(dx, dy)")
      .def_readwrite("suboptimality", &PlannerSettings::suboptimality,
                     "W >= 1: the plan's cost is at most W x the optimum (1: optimal)")
      .def_readwrite("anytime", &PlannerSettings::anytime,
                     "W > 1: after the first plan, restart with W halved towards 1, pruned by the best plan, until "
                     "the optimum is proven or a limit ends the run")
      .def_readwrite("incumbents", &PlannerSettings::incumbents,
                     "joint cost: cheap plans (sum cost, 4 moves) as upper bounds, and the answer when a limit ends "
                     "the search")
      .def_readwrite("incumbent_probe", &PlannerSettings::incumbent_probe,
                     "nodes generated before the incumbent searches first run (then 4x as many, ...)")
      .def("validate", &PlannerSettings::validate, "Raises InvalidInputError naming the field that breaks a rule.");

  py::class_<PlanStats> stats(m, "PlanStats", "Effort counters of one planner run; FIELDS lists them.");
  stats.def(py::init<>(), "All counters zero (first_solution_s NaN).");
  py::list fields;
  PlanStats::visit_fields([&](const char* name, auto member, StatMerge, const char* doc) {
    stats.def_readonly(name, member, doc);
    using Value = std::remove_reference_t<decltype(std::declval<PlanStats&>().*member)>;
    fields.append(py::make_tuple(name, std::is_integral_v<Value> ? "int" : "float", doc));
  });
  // (name, "int" or "float", meaning) of every counter, in order.
  stats.attr("FIELDS") = py::tuple(fields);
  stats.def(
      "as_dict",
      [](const PlanStats& s) {
        py::typing::Dict<py::str, py::typing::Union<py::int_, py::float_>> d;
        PlanStats::visit_fields([&](const char* name, auto member, StatMerge, const char*) { d[name] = s.*member; });
        return d;
      },
      "Every counter by name (FIELDS order).");

  py::class_<Diagnosis>(m, "Diagnosis", "Why a problem has no plan (reason, cluster, message).")
      .def_readonly("reason", &Diagnosis::reason)
      .def_readonly("cluster", &Diagnosis::cluster, "0-based, -1 when not about one cluster")
      .def_readonly("message", &Diagnosis::message);

  py::class_<PlanResult>(m, "PlanResult", "Outcome of a planner run: status, waypoints, cost, statistics.")
      .def_readonly("status", &PlanResult::status)
      .def_property_readonly("solved", [](const PlanResult& r) { return r.status == PlanStatus::Solved; })
      .def_property_readonly("has_plan", &PlanResult::has_plan,
                             "a plan is there: solved, or a limit ended the run with the best certified plan it had")
      .def_readonly("cost", &PlanResult::cost, "P44 cost of the waypoints (m)")
      .def_readonly("objective", &PlanResult::objective, "the optimised cost (joint or sum) (m)")
      .def_readonly("stats", &PlanResult::stats)
      .def_readonly("diagnosis", &PlanResult::diagnosis)
      .def_property_readonly(
          "waypoints",
          [](const PlanResult& r) {
            const int clusters = r.waypoints.empty() ? 0 : static_cast<int>(r.waypoints.front().size() / 3);
            return waypoints_array(r, clusters);
          },
          "(K, m, 3, 2) joint configurations, start first (m); empty when not solved")
      .def_property_readonly("cost_trace", &cost_trace_array,
                             "(n, 2) rows (seconds since the call started, best P44 cost then) at every improvement")
      .def_readonly("unsimplified_cost", &PlanResult::unsimplified_cost,
                    "P44 cost before path simplification; NaN if none ran")
      .def_readonly("notes", &PlanResult::notes, "warnings the planner library reported during the run");

  m.def(
      "path_cost",
      [](const Array& waypoints, CostKind kind) {
        return path_cost(py_conv::to_waypoint_list(waypoints, "waypoints"), kind);
      },
      py::arg("waypoints"), py_enum::arg("kind", CostKind::Joint),
      "Path cost of waypoints (K, m, 3, 2) (m): 'joint' (P44) sums the steps' Euclidean lengths in the 6m-dimensional "
      "leader space; 'sum' sums every leader's own path length.");

  py::class_<PlanLowerBounds>(
      m, "PlanLowerBounds", "Proven lower bounds on the cost of every certified plan (docs/planning.md#lower-bounds).")
      .def_readonly("straight_line", &PlanLowerBounds::straight_line,
                    "||goal - start|| in the 6m-dimensional leader space (joint), or the sum of leader distances (m)")
      .def_readonly("obstacle_aware", &PlanLowerBounds::obstacle_aware,
                    "||d||_2 (joint) or sum d_l (sum), d_l each leader's shortest path around the NFZs inflated "
                    "by its clearance (m); inf when a goal is unreachable")
      .def_property_readonly(
          "leader_distance",
          [](const PlanLowerBounds& b) {
            return py::array_t<double>(static_cast<py::ssize_t>(b.leader_distance.size()), b.leader_distance.data());
          },
          "d_l per leader, (3m,) (m)")
      .def_property_readonly("best", &PlanLowerBounds::best, "the tighter of the two (m)");
  m.def(
      "plan_lower_bounds",
      [](const StepChecker& checker, const Array& start, const Array& goal, CostKind kind) {
        return plan_lower_bounds(checker.problem(), py_conv::to_configuration(start, "start", checker.num_clusters()),
                                 py_conv::to_configuration(goal, "goal", checker.num_clusters()),
                                 kind == CostKind::Sum);
      },
      py::arg("checker"), py::arg("start"), py::arg("goal"), py_enum::arg("kind", CostKind::Joint),
      "Lower bounds on the cost ('joint' or 'sum') of any certified plan from start to goal, (m, 3, 2) each.");

  // Both planners take the same arguments; the GIL is released while they search.
  using Planner = PlanResult (*)(const StepChecker&, const Grid&, const std::vector<Vec2>&, const std::vector<Vec2>&,
                                 const PlannerSettings&, const ProgressCallback&);
  auto wrap = [](Planner planner) {
    return [planner](const StepChecker& checker, const Grid& grid, const Array& start, const Array& goal,
                     const PlannerSettings& settings, const PlannerProgress& progress) {
      const auto s = py_conv::to_configuration(start, "start", checker.num_clusters());
      const auto g = py_conv::to_configuration(goal, "goal", checker.num_clusters());
      const ProgressCallback callback = planner_progress(progress);
      py::gil_scoped_release release;
      return planner(checker, grid, s, g, settings, callback);
    };
  };
  m.def("plan_independent_groups", wrap(&plan_independent_groups), py::arg("checker"), py::arg("grid"),
        py::arg("start"), py::arg("goal"), py::arg("settings"), py::arg("progress") = py::none(),
        "Independence detection between clusters for cost 'sum' (exact for that additive cost): clusters are planned "
        "alone and merged only where their plans conflict. Same arguments and result as plan_astar.");
  m.def("plan_exhaustive", wrap(&plan_exhaustive), py::arg("checker"), py::arg("grid"), py::arg("start"),
        py::arg("goal"), py::arg("settings"), py::arg("progress") = py::none(),
        "Uniform-cost search over every certified joint step (docs/planning.md#reference-search): the reference the "
        "A* is tested against, exponential in the number of clusters. Uses settings.moves, settings.cost and the "
        "limits. Same arguments and result as plan_astar.");
  m.def("plan_astar", wrap(&plan_astar), py::arg("checker"), py::arg("grid"), py::arg("start"), py::arg("goal"),
        py::arg("settings"), py::arg("progress") = py::none(),
        "Optimal joint grid A* (docs/planning.md#joint-search). start/goal: (m, 3, 2) on grid nodes. Releases the "
        "GIL; `progress(stats)` is called about every 0.25 s and may return False to stop. Limits and infeasibility "
        "are statuses, not exceptions.");
}
