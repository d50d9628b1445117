if(SKEIN_WITH_DDS)
  # The ground station (and, with --spawn, the local harness) of a distributed run.
  add_executable(skein-ground
    ground_main.cpp
    ground_run.cpp
    ground_run_io.cpp
    ground_spawn.cpp
    ground_resume.cpp
  )
  target_link_libraries(skein-ground PRIVATE skein_monitor skein_dds skein_results skein::process)
  target_compile_options(skein-ground PRIVATE -Wall -Wextra -Wpedantic)
  # skein-ground --spawn starts the agents found next to it.
  add_dependencies(skein-ground skein-agent)
endif()
