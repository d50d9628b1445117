# The other programs, one folder each: the in-process simulator, Monte-Carlo sweeps, benchmarks,
# figures of a run folder, the scenario generator, the fleet launcher; and the heap allocation
# counter of the tests and benchmarks.
add_subdirectory(allocation_counter)
add_subdirectory(sim)
add_subdirectory(scenario)
add_subdirectory(sweep)
add_subdirectory(plot)
add_subdirectory(bench)
add_subdirectory(fleet)
