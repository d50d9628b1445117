# Child processes without a shell, for the programs that start others (skein-ground --spawn,
# skein-sweep, skein-bench, the figures' gnuplot) and for the tests that drive the programs from
# outside. Plain POSIX: no DDS, nothing of the core.
find_package(CLI11 REQUIRED)
add_library(skein_process STATIC src/process.cpp)
add_library(skein::process ALIAS skein_process)
target_include_directories(skein_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# cli.hpp: the command line of every program (exit code 2 for a bad one).
target_link_libraries(skein_process PUBLIC CLI11::CLI11 skein::protocol)
target_compile_options(skein_process PRIVATE -Wall -Wextra -Wpedantic)
