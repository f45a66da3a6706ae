add_library(mccd_core STATIC
  src/core/errors.cpp
  src/geometry/convex_polygon.cpp
  src/geometry/distance.cpp
  src/geometry/dyadic.cpp
  src/geometry/exact_polynomial.cpp
  src/geometry/moving_segment.cpp
  src/geometry/polynomial.cpp
  src/deformation/affine_map.cpp
  src/deformation/communication.cpp
  src/deformation/margins.cpp
  src/layout/lattice_layout.cpp
  src/safety/safety_problem.cpp
  src/safety/deformation_bound.cpp
  src/safety/step_checker.cpp
  src/safety/certified_minimum.cpp
  src/planning/exhaustive_search.cpp
  src/planning/grid.cpp
  src/planning/heuristics.cpp
  src/planning/independence_detection.cpp
  src/planning/infeasibility.cpp
  src/planning/joint_astar.cpp
  src/planning/lower_bound.cpp
  src/planning/plan_result.cpp
  src/planning/search/cluster_moves.cpp
  src/planning/search/exhaustive_environment.cpp
  src/planning/search/joint_environment.cpp
  src/planning/search/search_core.cpp
  src/planning/search_budget.cpp
  src/planning/subproblem.cpp
  src/planning/ompl_settings.cpp
  src/core/build_info.cpp
  src/trajectory/quintic.cpp
  src/trajectory/desired_trajectory.cpp
  src/dynamics/quadcopter_model.cpp
  src/dynamics/feedback_linearisation.cpp
  src/dynamics/controller_gains.cpp
  src/dynamics/outer_loop.cpp
  src/dynamics/theorem3.cpp
  src/sim/sim_setup.cpp
  src/sim/swarm_model.cpp
  src/sim/proximity.cpp
  src/sim/nfz_clearance.cpp
  src/sim/step_audit.cpp
  src/sim/simulate.cpp
)
add_library(mccd::core ALIAS mccd_core)
target_include_directories(mccd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mccd_core PUBLIC Eigen3::Eigen PRIVATE mccd_warnings)
# GMP through Boost.Multiprecision's header-only front end: the exact stages of the certifier's
# filtered predicates (docs/safety.md#exact-decisions). Boost's directory is added only where it is not
# the compiler's own (-isystem /usr/include breaks libstdc++'s #include_next).
if(NOT Boost_INCLUDE_DIRS IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
  target_include_directories(mccd_core SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
endif()
target_include_directories(mccd_core SYSTEM PRIVATE ${MCCD_GMP_INCLUDE_DIR})
target_link_libraries(mccd_core PRIVATE ${MCCD_GMP_LIBRARY})
# The build report is the one source that sees the version and whether OMPL is in.
set_property(SOURCE src/core/build_info.cpp APPEND PROPERTY COMPILE_DEFINITIONS MCCD_VERSION="${PROJECT_VERSION}")
if(MCCD_HAVE_OMPL)
  # OMPL stays private: no OMPL type appears in a public header, and only these sources (and the build
  # report) see OMPL's headers or MCCD_HAVE_OMPL. The rest of the library compiles the same with or without
  # OMPL, so a compiler cache shares those objects between the builds of make test.
  add_library(mccd_ompl OBJECT
    src/planning/ompl/bounded_informed_sampler.cpp
    src/planning/ompl/certified_validity.cpp
    src/planning/ompl/deformation_sampler.cpp
    src/planning/ompl/log_capture.cpp
    src/planning/ompl/planner_factory.cpp
    src/planning/ompl/run_monitor.cpp
    src/planning/ompl/ompl_planner.cpp
  )
  target_include_directories(mccd_ompl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(mccd_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(mccd_ompl PRIVATE Eigen3::Eigen mccd_warnings)
  target_link_libraries(mccd_core PRIVATE mccd_ompl ${OMPL_LIBRARIES})
  set_property(SOURCE src/core/build_info.cpp APPEND PROPERTY COMPILE_DEFINITIONS MCCD_HAVE_OMPL=1)
  set_property(SOURCE src/core/build_info.cpp APPEND PROPERTY INCLUDE_DIRECTORIES ${OMPL_INCLUDE_DIRS})  # OMPL_VERSION
else()
  target_sources(mccd_core PRIVATE src/planning/ompl_unavailable.cpp)
endif()
