# Mission-side programs, one folder each (fleet/: skein-fleet, the launcher of a fleet over
# hosts), over the libraries they share (lib/: run outputs, CLI
# helpers, figures and the run report; process/: child processes started without a shell). The
# ground station's protocol core (ground/monitor/) is pure and built without SKEIN_WITH_DDS too,
# for its unit tests; the ground station itself needs DDS.
add_subdirectory(process)
add_subdirectory(lib)
add_subdirectory(allocation_counter)
add_subdirectory(ground)
add_subdirectory(sim)
add_subdirectory(scenario)
add_subdirectory(sweep)
add_subdirectory(plot)
add_subdirectory(bench)
add_subdirectory(fleet)
