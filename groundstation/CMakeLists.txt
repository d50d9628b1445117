# The ground station (skein-ground, src/) over its pure protocol core (monitor/: RunMonitor, built
# without SKEIN_WITH_DDS too, for its unit tests), the run outputs it writes (results/: run files,
# summary, report, figures; the tools write the same) and child processes (process/).
add_subdirectory(process)
add_subdirectory(results)
add_subdirectory(monitor)
add_subdirectory(src)
