# Monte-Carlo campaigns: skein-sim once per seed, the runs' totals, report and figures. Runs the
# skein-sim found next to it.
add_executable(skein-sweep
  sweep_main.cpp
  sweep_run.cpp
  sweep_results.cpp
  sweep_report.cpp
  sweep_figures.cpp
  sweep_study.cpp
)
# The campaign's figures and totals reuse the run report's internals (plot_internal.hpp).
target_include_directories(skein-sweep PRIVATE ${PROJECT_SOURCE_DIR}/groundstation/results/src)
target_link_libraries(skein-sweep PRIVATE skein_results skein::process)
target_compile_options(skein-sweep PRIVATE -Wall -Wextra -Wpedantic)
add_dependencies(skein-sweep skein-sim)
