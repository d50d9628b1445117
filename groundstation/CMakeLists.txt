# Mission-side programs: the in-process simulator (no DDS) and, with SKEIN_WITH_DDS, the ground
# station. The library holds what both share: the run's output files and the CLI helpers.
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_library(skein_groundstation STATIC
  src/run_output.cpp
)
target_include_directories(skein_groundstation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_groundstation PUBLIC skein::common spdlog::spdlog CLI11::CLI11)
target_compile_options(skein_groundstation PRIVATE -Wall -Wextra -Wpedantic)

add_executable(skein-sim src/sim_main.cpp)
target_link_libraries(skein-sim PRIVATE skein_groundstation)
target_compile_options(skein-sim PRIVATE -Wall -Wextra -Wpedantic)

# Figures and the run report (issue 4).
include(${CMAKE_CURRENT_SOURCE_DIR}/plots.cmake OPTIONAL)
