# Scenario files: loading and validation (naming file, key and value), random starts, the
# generator of N-UAV scenarios, obstacle schedules.
find_package(yaml-cpp REQUIRED)
skein_core_library(skein_scenario
  src/scenario.cpp src/scenario_reference.cpp src/scenario_uavs.cpp src/slot_flyability.cpp src/scenario_ranges.cpp src/yaml_fields.cpp
  src/random_init.cpp src/reference_path.cpp src/scenario_families.cpp src/scenario_families_yaml.cpp src/scenario_generator.cpp src/generated_scenario.cpp src/scenario_document.cpp src/obstacle_schedule.cpp)
target_link_libraries(skein_scenario PUBLIC skein::safety skein::controller skein::model
                      yaml-cpp)  # yaml-cpp: skein/scenario/yaml_fields.hpp
