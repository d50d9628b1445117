# skein-bench: solver comparison on recorded NMPC instances, allocation count, end-to-end runs
# (the fleet rows start skein-fleet and deploy/hosts.sh).
# Not a test: deploy/bench.sh runs it; ctest only checks that it runs on a tiny size.
add_executable(skein-bench bench_main.cpp bench_record.cpp bench_solve.cpp bench_tables.cpp bench_e2e.cpp
  bench_runs.cpp bench_children.cpp bench_fleet.cpp bench_udp_floor.cpp)
target_link_libraries(skein-bench PRIVATE skein_results skein_allocation_counter skein::process)
if(SKEIN_WITH_DDS)  # the Fast DDS floor of the fleet rows
  target_sources(skein-bench PRIVATE bench_dds_floor.cpp)
  target_link_libraries(skein-bench PRIVATE skein_dds)
  target_compile_definitions(skein-bench PRIVATE SKEIN_BENCH_DDS_FLOOR=1)
endif()
target_compile_options(skein-bench PRIVATE -Wall -Wextra -Wpedantic)

if(BUILD_TESTING)
  # Only that it runs and writes its JSON: no timing is asserted anywhere.
  add_test(NAME skein_bench_runs_tiny
           COMMAND skein-bench --tiny --scenarios ${PROJECT_SOURCE_DIR}/deploy/scenarios
                   --out ${CMAKE_CURRENT_BINARY_DIR}/bench_tiny.json)
  set_tests_properties(skein_bench_runs_tiny PROPERTIES TIMEOUT 300 FIXTURES_SETUP bench_tiny)
  # Every sweep family's worlds are solved in safe mode, with no heap allocation in a control step.
  add_test(NAME skein_bench_tiny_solves_every_family
           COMMAND python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['safe']['families']; \
want={'large_obstacles','obstacle_field','popup','moving','tight_start','head_on','wind_degraded'}; \
assert set(f)==want, sorted(f); \
assert all(v['solve_every_step']['instances']>0 and v['allocations_per_step']['steps']>0 and \
v['allocations_per_step']['allocations']==0 for v in f.values()), f"
                   ${CMAKE_CURRENT_BINARY_DIR}/bench_tiny.json)
  set_tests_properties(skein_bench_tiny_solves_every_family PROPERTIES TIMEOUT 60 FIXTURES_REQUIRED bench_tiny)
endif()
add_dependencies(skein-bench skein-fleet)  # the fleet rows
