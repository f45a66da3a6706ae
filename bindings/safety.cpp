#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "conversions.hpp"
#include "mccd/safety/step_checker.hpp"
#include "str_enum.hpp"

namespace py = pybind11;
using namespace mccd;
using py_conv::Array;

void bind_safety(py::module_& m) {
  m.attr("CERTIFIER_MAX_COORDINATE") = kCertifierMaxCoordinate;
  m.def(
      "decision_stage_counts",
      []() {
        const DecisionStageCounts c = decision_stage_counts();
        return std::map<std::string, std::uint64_t>{
            {"filter", c.filter}, {"tracked", c.tracked}, {"exact_ends", c.exact_ends}, {"exact_roots", c.exact_roots}};
      },
      "How many deformation verdicts each stage of the filtered predicate gave while counting was on "
      "(set_decision_stage_counting): filter, tracked, exact_ends, exact_roots (docs/safety.md#exact-decisions). "
      "Process-wide.");
  m.def("set_decision_stage_counting", &set_decision_stage_counting, py::arg("on"),
        "Turns the deformation predicate's stage counters on or off (off by default; the counts are kept).");
  m.def("reset_decision_stage_counts", &reset_decision_stage_counts, "Sets every stage count to 0.");
  py_enum::bind<CheckMode>(
      m, "CheckMode",
      "How the certifier decides: 'certified' (docs/safety.md) or 'paper' (the paper's vertex-only "
      "conditions at the waypoints; not sufficient, for comparison).");
  py_enum::bind<ConditionKind>(
      m, "ConditionKind",
      "The conditions of a valid step that a step certificate reports (docs/safety.md#a-valid-step).");
  py::class_<Airspace>(m, "Airspace", "Axis-aligned flight area [xmin, xmax] x [ymin, ymax] (m).")
      .def(py::init([](double xmin, double xmax, double ymin, double ymax) {
             Airspace a{xmin, xmax, ymin, ymax};
             a.validate();
             return a;
           }),
           py::arg("xmin"), py::arg("xmax"), py::arg("ymin"), py::arg("ymax"))
      .def_readonly("xmin", &Airspace::xmin)
      .def_readonly("xmax", &Airspace::xmax)
      .def_readonly("ymin", &Airspace::ymin)
      .def_readonly("ymax", &Airspace::ymax)
      .def(
          "clearance", [](const Airspace& a, const Array& p) { return a.clearance(py_conv::to_vec2(p, "point")); },
          py::arg("point"), "Signed distance of point (2,) to the boundary: >= 0 inside, < 0 outside (m).");

  py::class_<ClusterSafety>(m, "ClusterSafety", "A cluster's initial leading triangle and Theorem 1 numbers.")
      .def(py::init(
               [](const Array& initial_leaders, double lambda_min, double delta, double eps, const std::string& name) {
                 return ClusterSafety{py_conv::to_triangle(initial_leaders, "initial_leaders"), lambda_min, delta, eps,
                                      name};
               }),
           py::arg("initial_leaders"), py::arg("lambda_min"), py::arg("delta"), py::arg("eps"), py::arg("name") = "")
      .def_readonly("lambda_min", &ClusterSafety::lambda_min)
      .def_readonly("delta", &ClusterSafety::delta)
      .def_readonly("eps", &ClusterSafety::eps)
      .def_readonly("name", &ClusterSafety::name);

  py::class_<SafetyProblem>(m, "SafetyProblem", "Airspace, clusters and no-fly zones the certifier checks against.")
      .def(py::init([](const Airspace& airspace, std::vector<ClusterSafety> clusters, std::vector<ConvexPolygon> nfzs,
                       CheckMode mode) {
             SafetyProblem p{airspace, std::move(clusters), std::move(nfzs), mode};
             p.validate();
             return p;
           }),
           py::arg("airspace"), py::arg("clusters"), py::arg("nfzs") = std::vector<ConvexPolygon>{},
           py_enum::arg("mode", SafetyProblem{}.mode),
           "mode: 'certified' (docs/safety.md, default) or 'paper' (vertex-only conditions at waypoints; not "
           "sufficient).")
      .def_readonly("mode", &SafetyProblem::mode)
      .def_property_readonly("num_clusters", [](const SafetyProblem& p) { return p.clusters.size(); });

  py::class_<ConditionResult>(m, "ConditionResult", "One condition's verdict and margins over a step.")
      .def_readonly("kind", &ConditionResult::kind)
      .def_readonly("cluster", &ConditionResult::cluster)
      .def_readonly("other", &ConditionResult::other)
      .def_readonly("satisfied", &ConditionResult::satisfied)
      .def_readonly("decided", &ConditionResult::decided)
      .def_readonly("margin", &ConditionResult::margin)
      .def_readonly("margin_lower", &ConditionResult::margin_lower)
      .def_readonly("beta_at_min", &ConditionResult::beta_at_min)
      .def_property_readonly("violation_beta",
                             [](const ConditionResult& r) { return r.satisfied ? std::nan("") : r.violation_beta; })
      .def_readonly("description", &ConditionResult::description)
      .def("describe", [](const ConditionResult& r) { return r.description; })
      .def("__repr__", [](const ConditionResult& r) {
        return "<ConditionResult " + r.description + ": " + (r.satisfied ? "ok" : "VIOLATED") + ", margin " +
               fmt(r.margin) + ">";
      });

  py::class_<StepCertificate>(m, "StepCertificate", "Verdict on one joint step, with every condition.")
      .def_readonly("valid", &StepCertificate::valid)
      .def_readonly("conditions", &StepCertificate::conditions)
      .def_property_readonly("inconsistency", &certificate_inconsistency,
                             "'' when verdict and margins agree (always, by construction), else what disagrees")
      .def_property_readonly(
          "first_violation",
          [](const StepCertificate& c) -> std::optional<ConditionResult> {
            if (c.first_violation < 0) return std::nullopt;
            return c.conditions[static_cast<std::size_t>(c.first_violation)];
          },
          "the violation with the smallest violation_beta, None when valid");

  py::class_<StepChecker>(m, "StepChecker", "Certified validity of straight-line joint steps (docs/safety.md).")
      .def(py::init<SafetyProblem>(), py::arg("problem"))
      .def_property_readonly("num_clusters", &StepChecker::num_clusters)
      .def(
          "is_valid_step",
          [](const StepChecker& c, const Array& frm, const Array& to) {
            const auto f = py_conv::to_configuration(frm, "frm", c.num_clusters());
            const auto t = py_conv::to_configuration(to, "to", c.num_clusters());
            return c.is_valid_step(f.data(), t.data());
          },
          py::arg("frm"), py::arg("to"),
          "True iff the straight joint step (m, 3, 2) -> (m, 3, 2) is valid for every beta.")
      .def(
          "valid_steps",
          [](const StepChecker& c, const Array& waypoints) {
            const auto w = py_conv::to_waypoint_list(waypoints, "waypoints");
            require(w.front().size() == static_cast<std::size_t>(3 * c.num_clusters()), ErrorCode::BadShape,
                    "waypoints: (K, m, 3, 2) with m = " + std::to_string(c.num_clusters()) + " clusters expected",
                    at("waypoints"));
            py::array_t<bool> out(static_cast<py::ssize_t>(w.size() - 1));
            bool* valid = out.mutable_data();
            {
              py::gil_scoped_release release;
              for (std::size_t k = 0; k + 1 < w.size(); ++k) valid[k] = c.is_valid_step(w[k].data(), w[k + 1].data());
            }
            return out;
          },
          py::arg("waypoints"),
          "(K - 1,) bool: whether each straight step of the path (K, m, 3, 2) is valid for every beta.")
      .def(
          "is_valid_configuration",
          [](const StepChecker& c, const Array& cfg) {
            const auto p = py_conv::to_configuration(cfg, "configuration", c.num_clusters());
            return c.is_valid_configuration(p.data());
          },
          py::arg("configuration"))
      .def(
          "certify_step",
          [](const StepChecker& c, const Array& frm, const Array& to) {
            const auto f = py_conv::to_configuration(frm, "frm", c.num_clusters());
            const auto t = py_conv::to_configuration(to, "to", c.num_clusters());
            return c.certify_step(f.data(), t.data());
          },
          py::arg("frm"), py::arg("to"),
          "Full certificate of a step: verdict, first violation, margins of every condition.")
      .def(
          "certify_configuration",
          [](const StepChecker& c, const Array& cfg) {
            const auto p = py_conv::to_configuration(cfg, "configuration", c.num_clusters());
            return c.certify_configuration(p.data());
          },
          py::arg("configuration"));
}
