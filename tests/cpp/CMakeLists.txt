find_package(doctest REQUIRED)
include(doctest)  # doctest_discover_tests: one ctest entry per TEST_CASE
file(GLOB MCCD_CPP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The OMPL planner's tests exist only where OMPL does, the "not available" test only where it does not:
# a test that returned early would count as passed with no assertion.
if(MCCD_HAVE_OMPL)
  list(REMOVE_ITEM MCCD_CPP_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/test_ompl_unavailable.cpp)
else()
  list(REMOVE_ITEM MCCD_CPP_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/test_ompl.cpp)
endif()
add_executable(mccd_tests main.cpp ${MCCD_CPP_TESTS})
target_link_libraries(mccd_tests PRIVATE mccd::core doctest::doctest mccd_warnings)
# The exact-arithmetic tests include Boost.Multiprecision's GMP front end (see cpp/CMakeLists.txt).
target_include_directories(mccd_tests SYSTEM PRIVATE ${MCCD_GMP_INCLUDE_DIR})
if(NOT Boost_INCLUDE_DIRS IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
  target_include_directories(mccd_tests SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
endif()
doctest_discover_tests(mccd_tests)
