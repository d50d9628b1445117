# Figures and the run report (issue 4): makeRunArtifacts in skein_groundstation (so skein-sim and
# skein-ground can call it), the skein-plot executable, and their test. Figures are drawn by
# gnuplot at run time (Debian gnuplot-nox); the test reads the PNGs back with libpng.
target_sources(skein_groundstation PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/plot_data.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/plot_figures.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/plot_artifacts.cpp
)

add_executable(skein-plot ${CMAKE_CURRENT_LIST_DIR}/src/plot_main.cpp)
target_link_libraries(skein-plot PRIVATE skein_groundstation)
target_compile_options(skein-plot PRIVATE -Wall -Wextra -Wpedantic)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  find_package(PNG REQUIRED)
  include(GoogleTest)
  # test_report.cpp checks the report's verdicts on synthetic run data (plot_internal.hpp).
  add_executable(skein_plot_tests ${PROJECT_SOURCE_DIR}/tests/test_plots.cpp
                                  ${PROJECT_SOURCE_DIR}/tests/test_report.cpp)
  target_include_directories(skein_plot_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src)
  target_link_libraries(skein_plot_tests PRIVATE skein_groundstation PNG::PNG GTest::gtest_main)
  target_compile_options(skein_plot_tests PRIVATE -Wall -Wextra -Wpedantic)
  target_compile_definitions(skein_plot_tests PRIVATE
    SKEIN_SIM_BIN="$<TARGET_FILE:skein-sim>"
    SKEIN_PLOT_BIN="$<TARGET_FILE:skein-plot>")
  add_dependencies(skein_plot_tests skein-sim skein-plot)
  gtest_discover_tests(skein_plot_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
