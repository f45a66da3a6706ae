// plan_ompl(): the OMPL formulation of docs/planning.md#ompl-planners (see ompl_planner.hpp for the contract).
#include "mccd/planning/ompl_planner.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

#include "bounded_informed_sampler.hpp"
#include "certified_validity.hpp"
#include "deformation_sampler.hpp"
#include "leader_state.hpp"
#include "log_capture.hpp"
#include "mccd/core/errors.hpp"
#include "mccd/planning/infeasibility.hpp"
#include "planner_factory.hpp"
#include "run_monitor.hpp"

namespace mccd {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_detail::RunMonitor;

namespace {

// OMPL's seeding and logging are process-wide, so runs are serialised: a seed then selects one
// run, whatever other threads do.
std::mutex& run_mutex() {
  static std::mutex m;
  return m;
}

void require_configuration(const std::vector<Vec2>& config, std::size_t leaders, const char* what) {
  require(config.size() == leaders, ErrorCode::BadShape,
          std::string(what) + " must hold " + std::to_string(leaders) + " leader positions, got " +
              std::to_string(config.size()),
          at(what));
  for (std::size_t i = 0; i < config.size(); ++i)
    require(config[i].allFinite(), ErrorCode::NotFinite, std::string(what) + " has a non-finite coordinate",
            at(what, static_cast<int>(i)));
}

ob::SpaceInformationPtr leader_space(const StepChecker& checker, const OmplSettings& settings,
                                     const std::vector<Vec2>& start, const std::vector<Vec2>& goal,
                                     ompl_detail::CheckCounters& counters) {
  const unsigned dim = static_cast<unsigned>(6 * checker.num_clusters());
  auto space = std::make_shared<ob::RealVectorStateSpace>(dim);
  const Airspace& a = checker.problem().airspace;
  ob::RealVectorBounds bounds(dim);
  for (unsigned i = 0; i < dim; i += 2) {
    bounds.setLow(i, a.xmin);
    bounds.setHigh(i, a.xmax);
    bounds.setLow(i + 1, a.ymin);
    bounds.setHigh(i + 1, a.ymax);
  }
  space->setBounds(bounds);
  if (settings.sampler == OmplSampler::Deformation)  // every planner's samples, informed ones until a first plan
    space->setStateSamplerAllocator([&checker, start, goal](const ob::StateSpace* s) -> ob::StateSamplerPtr {
      return std::make_shared<ompl_detail::DeformationSampler>(s, checker, start, goal);
    });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<ompl_detail::CertifiedStateValidity>(si, checker, counters));
  si->setMotionValidator(std::make_shared<ompl_detail::CertifiedMotionValidator>(si, checker, counters));
  si->setup();
  return si;
}

double distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double sq = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sq += (a[i] - b[i]).squaredNorm();
  return std::sqrt(sq);
}

// RRT*-family paths toward a straight stretch keep every tree vertex on it (thousands of
// collinear steps). Consecutive steps that continue in the same direction, to rounding, become
// one step when that step certifies; the cost cannot grow (triangle inequality).
std::vector<std::vector<Vec2>> merge_collinear_steps(const StepChecker& checker, std::vector<std::vector<Vec2>> path) {
  std::vector<std::vector<Vec2>> out;
  for (std::vector<Vec2>& next : path) {
    if (out.size() >= 2) {
      const std::vector<Vec2>& a = out[out.size() - 2];
      const std::vector<Vec2>& b = out.back();
      const double via = distance(a, b) + distance(b, next);
      if (distance(a, next) >= via * (1 - 1e-9) && checker.is_valid_step(a.data(), next.data())) out.pop_back();
    }
    out.push_back(std::move(next));
  }
  return out;
}

// Waypoints of an OMPL path: exact start, exact goal, no repeated configuration, every step
// re-certified (the planner already used the same predicate; this guards the conversion).
std::vector<std::vector<Vec2>> certified_waypoints(const StepChecker& checker, const og::PathGeometric& path,
                                                   const std::vector<Vec2>& start, const std::vector<Vec2>& goal) {
  std::vector<std::vector<Vec2>> out;
  std::vector<Vec2> config(start.size());
  for (std::size_t k = 0; k < path.getStateCount(); ++k) {
    ompl_detail::to_config(path.getState(static_cast<unsigned>(k)), config);
    if (out.empty() || config != out.back()) out.push_back(config);
  }
  if (out.empty() || out.front() != start)
    throw NumericalError("ompl: the planner's path does not start at the start", ErrorCode::UncertifiedPath);
  if (out.back() != goal) {
    double gap = 0;
    for (std::size_t i = 0; i < goal.size(); ++i) gap = std::max(gap, (out.back()[i] - goal[i]).norm());
    if (gap > 1e-9)
      throw NumericalError("ompl: the planner's path ends " + fmt(gap) + " m from the goal",
                           ErrorCode::UncertifiedPath);
    out.back() = goal;
    if (out.size() > 1 && out[out.size() - 2] == goal) out.pop_back();
  }
  for (std::size_t k = 1; k < out.size(); ++k)
    if (!checker.is_valid_step(out[k - 1].data(), out[k].data()))
      throw NumericalError("ompl: step " + std::to_string(k - 1) + " of the planner's path is not certified",
                           ErrorCode::UncertifiedPath);
  return merge_collinear_steps(checker, std::move(out));
}

}  // namespace

std::vector<std::vector<Vec2>> simplify_path_ompl(const StepChecker& checker,
                                                  const std::vector<std::vector<Vec2>>& waypoints, double time_limit_s,
                                                  std::int64_t seed) {
  const std::size_t leaders = static_cast<std::size_t>(3 * checker.num_clusters());
  require(!waypoints.empty(), ErrorCode::BadShape, "simplify_path_ompl: no waypoints", at("waypoints"));
  for (const std::vector<Vec2>& w : waypoints) require_configuration(w, leaders, "waypoints");
  for (std::size_t k = 1; k < waypoints.size(); ++k)
    require(checker.is_valid_step(waypoints[k - 1].data(), waypoints[k].data()), ErrorCode::InvalidArgument,
            "simplify_path_ompl: step " + std::to_string(k) + " of the input is not certified", at("waypoints"));
  OmplSettings settings;
  settings.time_limit_s = time_limit_s;
  settings.seed = seed;
  settings.sampler = OmplSampler::Uniform;  // the simplifier samples only along the path
  settings.validate();
  if (waypoints.size() < 3) return waypoints;
  std::lock_guard<std::mutex> serialised(run_mutex());
  ompl_detail::ScopedLogCapture log;
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(settings.seed));
  ompl_detail::CheckCounters counters;
  const ob::SpaceInformationPtr si = leader_space(checker, settings, waypoints.front(), waypoints.back(), counters);
  og::PathGeometric path(si);
  ob::ScopedState<> state(si->getStateSpace());
  for (const std::vector<Vec2>& w : waypoints) {
    ompl_detail::from_config(w, state.get());
    path.append(state.get());
  }
  const auto t0 = RunMonitor::Clock::now();
  const ob::PlannerTerminationCondition ptc([t0, time_limit_s] {
    return std::chrono::duration<double>(RunMonitor::Clock::now() - t0).count() >= time_limit_s;
  });
  og::PathSimplifier simplifier(si);  // no goal: the path keeps its exact last state
  simplifier.simplify(path, ptc, /*atLeastOnce=*/true);
  try {
    std::vector<std::vector<Vec2>> out = certified_waypoints(checker, path, waypoints.front(), waypoints.back());
    if (joint_path_cost(out) < joint_path_cost(waypoints)) return out;
  } catch (const NumericalError&) {
    // A smoothed piece the certified check cannot decide: the input stays the answer.
  }
  return waypoints;
}

std::vector<std::vector<Vec2>> sample_ompl_states(const StepChecker& checker, const std::vector<Vec2>& start,
                                                  const std::vector<Vec2>& goal, OmplSampler sampler, int count,
                                                  std::int64_t seed) {
  const std::size_t leaders = static_cast<std::size_t>(3 * checker.num_clusters());
  require_configuration(start, leaders, "start");
  require_configuration(goal, leaders, "goal");
  require(count >= 0 && count <= 10'000'000, ErrorCode::OutOfRange,
          "sample_ompl_states: count must be in [0, 10^7], got " + std::to_string(count), at("count"));
  OmplSettings settings;
  settings.sampler = sampler;
  settings.seed = seed;
  settings.validate();
  std::lock_guard<std::mutex> serialised(run_mutex());
  ompl_detail::ScopedLogCapture log;  // OMPL's note that reseeding a used generator is not repeatable
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(settings.seed));
  ompl_detail::CheckCounters counters;
  const ob::SpaceInformationPtr si = leader_space(checker, settings, start, goal, counters);
  const ob::StateSamplerPtr draw = si->allocStateSampler();
  ob::ScopedState<> state(si->getStateSpace());
  std::vector<std::vector<Vec2>> out(static_cast<std::size_t>(count), std::vector<Vec2>(leaders));
  for (std::vector<Vec2>& config : out) {
    draw->sampleUniform(state.get());
    ompl_detail::to_config(state.get(), config);
  }
  return out;
}

PlanResult plan_ompl(const StepChecker& checker, const std::vector<Vec2>& start, const std::vector<Vec2>& goal,
                     const OmplSettings& settings, const ProgressCallback& progress) {
  const auto t0 = RunMonitor::Clock::now();
  settings.validate();
  const std::size_t leaders = static_cast<std::size_t>(3 * checker.num_clusters());
  require_configuration(start, leaders, "start");
  require_configuration(goal, leaders, "goal");

  std::lock_guard<std::mutex> serialised(run_mutex());
  PlanResult result;
  const auto seconds = [&t0] { return std::chrono::duration<double>(RunMonitor::Clock::now() - t0).count(); };
  result.diagnosis = diagnose_before_search(checker, start, goal);
  if (result.diagnosis.found()) {
    result.status = PlanStatus::NoSolution;
    result.stats.time_s = seconds();
    return result;
  }
  if (start == goal) {
    result.status = PlanStatus::Solved;
    result.waypoints = {start};
    result.stats.time_s = seconds();
    record_final_solution(result);
    return result;
  }

  ompl_detail::ScopedLogCapture log;
  ompl::RNG::setSeed(
      static_cast<std::uint_fast32_t>(settings.seed));  // before any OMPL object draws its generator's seed
  ompl_detail::CheckCounters counters;
  const ob::SpaceInformationPtr si = leader_space(checker, settings, start, goal, counters);
  ob::ScopedState<> s(si->getStateSpace()), g(si->getStateSpace());
  ompl_detail::from_config(start, s.get());
  ompl_detail::from_config(goal, g.get());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, g);  // threshold: machine epsilon, i.e. the goal state itself

  // Path length in R^{6m} is the P44 cost. ||goal - start|| bounds every plan from below, so a
  // plan within the tolerance of it is provably near-optimal and the run may stop.
  RunMonitor monitor(t0, settings.time_limit_s, settings.max_memory_mb, progress, counters);
  auto objective =
      std::make_shared<ompl_detail::BoundedPathLengthObjective>(si, [&monitor] { return monitor.should_stop(); });
  const double lower_bound = si->distance(s.get(), g.get());
  objective->setCostThreshold(
      ob::Cost(settings.optimality_tolerance > 0 ? lower_bound * (1 + settings.optimality_tolerance) : 0.0));
  pdef->setOptimizationObjective(objective);

  pdef->setIntermediateSolutionCallback([&monitor](const ob::Planner*, const std::vector<const ob::State*>&,
                                                   const ob::Cost cost) { monitor.record(cost.value()); });
  ompl_detail::PlannerChoice choice = ompl_detail::make_planner(settings.planner, si, settings.range);
  choice.planner->setProblemDefinition(pdef);
  choice.planner->setup();
  monitor.set_cost_probe(choice.best_cost, choice.probe);

  const ob::PlannerTerminationCondition ptc([&monitor] { return monitor.should_stop(); });
  const ob::PlannerStatus status = choice.planner->solve(ptc);
  monitor.rethrow_callback_error();
  if (status == ob::PlannerStatus::INVALID_START || status == ob::PlannerStatus::INVALID_GOAL ||
      status == ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE || status == ob::PlannerStatus::CRASH ||
      status == ob::PlannerStatus::ABORT) {
    std::string notes;
    for (const std::string& n : log.messages()) notes += "; " + n;
    throw NumericalError(
        "ompl: planner '" + to_string(settings.planner) + "' ended with status '" + status.asString() + "'" + notes,
        ErrorCode::PlannerFailed);
  }

  if (pdef->hasExactSolution()) {
    const ob::PathPtr solution = pdef->getSolutionPath();
    const og::PathGeometric& found = *solution->as<og::PathGeometric>();
    monitor.record(found.length());
    bool simplified = false;
    if (settings.simplifies()) {
      result.unsimplified_cost = found.length();
      og::PathGeometric path(found);
      og::PathSimplifier simplifier(si);  // no goal: the path must keep the exact goal state
      simplifier.simplify(path, ptc, /*atLeastOnce=*/false);
      monitor.rethrow_callback_error();
      // Smoothing splits segments and checks only the pieces it moves; a piece the certified check
      // cannot decide must not cost the plan that was found: fall back to it.
      try {
        result.waypoints = certified_waypoints(checker, path, start, goal);
        monitor.record(path.length());
        simplified = true;
      } catch (const NumericalError& e) {
        log.add("simplified path rejected, the planner's own path is returned: " + std::string(e.what()));
      }
    }
    if (!simplified) result.waypoints = certified_waypoints(checker, found, start, goal);
    result.status = PlanStatus::Solved;
    result.cost = joint_path_cost(result.waypoints);
  } else {
    result.status = monitor.memory_exceeded() ? PlanStatus::MemoryLimit : PlanStatus::TimeLimit;
  }
  result.objective = result.cost;

  result.stats = monitor.stats();
  result.stats.peak_memory_mb = monitor.peak_memory_mb();  // before the graph copy below
  if (choice.vertex_count) {
    result.stats.generated = choice.vertex_count();
  } else if (choice.reports_graph) {
    ob::PlannerData graph(si);
    choice.planner->getPlannerData(graph);
    result.stats.generated = graph.numVertices();
  }
  result.stats.time_s = seconds();
  result.cost_trace = monitor.trace();
  if (result.status == PlanStatus::Solved) {
    // The trace ends at the returned plan's cost (recomputed from its merged waypoints).
    std::vector<CostSample>& trace = result.cost_trace;
    if (!trace.empty() && std::abs(trace.back().cost - result.cost) <= 1e-5 * result.cost)
      trace.back().cost = result.cost;
    else
      trace.push_back({result.stats.time_s, result.cost});
  } else {
    result.cost_trace.clear();  // approximate solutions are not plans
    result.stats.first_solution_s = std::numeric_limits<double>::quiet_NaN();
  }
  result.notes = log.messages();
  return result;
}

}  // namespace mccd
