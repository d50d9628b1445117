# skein-bench: solver comparison on recorded NMPC instances, allocation count, end-to-end runs
# (issue 5). Not a test: deploy/bench.sh runs it; ctest only checks that it runs on a tiny size.
# Interposes malloc for the whole executable it is linked into: benchmarks and tests only.
add_library(skein_allocation_counter OBJECT src/allocation_counter.cpp)
target_include_directories(skein_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_executable(skein-bench src/bench_main.cpp src/bench_e2e.cpp)
target_link_libraries(skein-bench PRIVATE skein_groundstation skein_allocation_counter)
target_compile_options(skein-bench PRIVATE -Wall -Wextra -Wpedantic)

if(BUILD_TESTING)
  # Only that it runs and writes its JSON: no timing is asserted anywhere.
  add_test(NAME skein_bench_runs_tiny
           COMMAND skein-bench --tiny --scenarios ${PROJECT_SOURCE_DIR}/deploy/scenarios
                   --out ${CMAKE_CURRENT_BINARY_DIR}/bench_tiny.json)
  set_tests_properties(skein_bench_runs_tiny PROPERTIES TIMEOUT 300)
endif()
