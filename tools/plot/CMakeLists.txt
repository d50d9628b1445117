# Figures and the run report of a finished run directory (the drawing lives in skein_results).
add_executable(skein-plot plot_main.cpp)
target_link_libraries(skein-plot PRIVATE skein_results skein::process)
target_compile_options(skein-plot PRIVATE -Wall -Wextra -Wpedantic)
