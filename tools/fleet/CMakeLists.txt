# skein-fleet: the ground station and the agents of one run started on the hosts of a fleet file
# (locally, in deploy/hosts.sh namespaces, or over ssh). skein_fleet is the pure part: the fleet
# file and the command lines (unit-tested); the launcher's processes are skein::process children.
add_library(skein_fleet STATIC fleet_file.cpp fleet_commands.cpp)
add_library(skein::fleet ALIAS skein_fleet)
target_include_directories(skein_fleet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_fleet PUBLIC skein::common)
target_compile_options(skein_fleet PRIVATE -Wall -Wextra -Wpedantic)

add_executable(skein-fleet fleet_main.cpp fleet_launch.cpp)
target_link_libraries(skein-fleet PRIVATE skein_fleet skein_results skein::process)
# The default --hosts-script (deploy/hosts.sh of this tree).
target_compile_definitions(skein-fleet PRIVATE SKEIN_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
target_compile_options(skein-fleet PRIVATE -Wall -Wextra -Wpedantic)
