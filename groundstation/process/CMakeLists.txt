# Child processes without a shell, for the programs that start others (skein-ground --spawn,
# skein-sweep, skein-bench, the figures' gnuplot) and for the tests that drive the programs from
# outside. Plain POSIX: no DDS, nothing of the core.
add_library(skein_process STATIC process.cpp)
add_library(skein::process ALIAS skein_process)
target_include_directories(skein_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(skein_process PRIVATE -Wall -Wextra -Wpedantic)
