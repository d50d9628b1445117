# What the programs share: the run's output files (written and read back), the CLI helpers, and
# the figures and run report (makeRunArtifacts, here so skein-sim and skein-ground can call it).
# Figures are drawn by gnuplot at run time (Debian gnuplot-nox).
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_library(skein_groundstation STATIC
  run_output.cpp
  run_files.cpp
  run_resume.cpp
  plot_data.cpp
  plot_script.cpp
  plot_series.cpp
  plot_style.cpp
  plot_tracks.cpp
  plot_errors.cpp
  plot_solves.cpp
  plot_figures.cpp
  report.cpp
  report_verdicts.cpp
  report_turn.cpp
  plot_artifacts.cpp
)
target_include_directories(skein_groundstation PUBLIC ${PROJECT_SOURCE_DIR}/groundstation/include)
target_link_libraries(skein_groundstation PUBLIC skein::common spdlog::spdlog CLI11::CLI11 PRIVATE skein::process)
target_compile_options(skein_groundstation PRIVATE -Wall -Wextra -Wpedantic)
