find_package(doctest REQUIRED)
include(doctest)  # doctest_discover_tests: one ctest entry per TEST_CASE
file(GLOB MCCD_CPP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(mccd_tests main.cpp ${MCCD_CPP_TESTS})
target_link_libraries(mccd_tests PRIVATE mccd::core doctest::doctest mccd_warnings)
doctest_discover_tests(mccd_tests)
