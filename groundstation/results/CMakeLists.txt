# What the programs share: the run's output files (written and read back), the CLI helpers, and
# the figures and run report (makeRunArtifacts, here so skein-sim and skein-ground can call it).
# Figures are drawn by gnuplot at run time (Debian gnuplot-nox).
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_library(skein_results STATIC
  src/run_output.cpp
  src/run_files.cpp
  src/run_resume.cpp
  src/plot_data.cpp
  src/plot_script.cpp
  src/plot_series.cpp
  src/plot_style.cpp
  src/plot_tracks.cpp
  src/plot_errors.cpp
  src/plot_solves.cpp
  src/plot_figures.cpp
  src/report.cpp
  src/report_communication.cpp
  src/report_verdicts.cpp
  src/report_turn.cpp
  src/plot_artifacts.cpp
)
add_library(skein::results ALIAS skein_results)
target_include_directories(skein_results PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_results PUBLIC skein::common skein::process spdlog::spdlog CLI11::CLI11)
target_compile_options(skein_results PRIVATE -Wall -Wextra -Wpedantic)
