find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(skein_unit_tests
  test_vehicle.cpp
  test_reference.cpp
  test_penalties.cpp
  test_neighbour.cpp
  test_nmpc.cpp
  test_scenario.cpp
  test_metrics.cpp
)
target_link_libraries(skein_unit_tests PRIVATE skein::common GTest::gtest_main)
target_compile_definitions(skein_unit_tests PRIVATE
  SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(skein_unit_tests DISCOVERY_TIMEOUT 60)

add_executable(skein_scenario_tests test_scenarios.cpp)
target_link_libraries(skein_scenario_tests PRIVATE skein::common GTest::gtest_main)
target_compile_definitions(skein_scenario_tests PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(skein_scenario_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
