# Integration tests of the distributed system. Built only with SKEIN_WITH_DDS.
#   skein_dds_tests          conversions, validation and QoS-profile reading (no network)
#   skein_integration_tests  skein-ground / skein-agent / skein-sim processes over Fast DDS on
#                            loopback; each test its own DDS domain (11 .. 94)
#   skein_hosts_tests        the same across network namespaces (deploy/hosts.sh; root only; 95 .. 99)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)

add_executable(skein_dds_tests test_dds_convert.cpp test_dds_convert_obstacles.cpp test_dds_qos.cpp test_dds_profile_checks.cpp test_dds_received.cpp
  test_dds_security_files.cpp test_dds_allocator.cpp)
target_link_libraries(skein_dds_tests PRIVATE skein_dds GTest::gtest_main)
target_compile_definitions(skein_dds_tests PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(skein_dds_tests DISCOVERY_TIMEOUT 60)

# A participant that publishes invalid samples into a run (the robustness test).
add_executable(skein_rogue_publisher rogue_publisher.cpp)
target_link_libraries(skein_rogue_publisher PRIVATE skein_dds)
# An outsider writing well-formed samples with the run's id (forger/forger.hpp; --help).
find_package(CLI11 REQUIRED)
add_executable(skein_forger forger/forger_main.cpp forger/forger.cpp)
target_link_libraries(skein_forger PRIVATE skein_dds CLI11::CLI11)

add_executable(skein_integration_tests test_dds_lockstep.cpp test_dds_lifecycle.cpp test_dds_inputs.cpp
  test_dds_obstacle_maps.cpp test_dds_outputs.cpp test_dds_identity.cpp test_dds_validation.cpp test_dds_rejoin.cpp
  test_dds_links.cpp)
# skein::common for the names of the log.csv columns (log_columns.hpp); skein_results for
# readJsonFile: the tests drive the programs from outside.
target_link_libraries(skein_integration_tests PRIVATE skein_results skein::common skein::process GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(skein_integration_tests PRIVATE
  SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SKEIN_BIN_DIR="$<TARGET_FILE_DIR:skein-ground>"
  SKEIN_ROGUE_BIN="$<TARGET_FILE:skein_rogue_publisher>"
  SKEIN_FORGER_BIN="$<TARGET_FILE:skein_forger>")
# A ground station killed and restarted with --resume (domains 67 .. 72; realtime and --spawn 90 .. 94).
target_sources(skein_integration_tests PRIVATE test_dds_resume.cpp test_dds_resume_realtime.cpp test_dds_resume_spawn.cpp)
# DDS Security: keys made by deploy/security/make_keys.sh at run time (domains 73 .. 77).
target_sources(skein_integration_tests PRIVATE test_dds_security.cpp)
# Forgeries by an outsider with DDS Security off (domains 78 .. 83).
target_sources(skein_integration_tests PRIVATE test_dds_forgery.cpp)
# skein-fleet: the launcher's modes, its dry run and its signals; deploy/systemd's units (domains
# 105 .. 110).
target_sources(skein_integration_tests PRIVATE test_fleet.cpp test_systemd_units.cpp)
add_dependencies(skein_integration_tests skein-ground skein-agent skein-sim skein_rogue_publisher skein_forger
  skein-fleet)
gtest_discover_tests(skein_integration_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 240 LABELS integration)

# Across hosts: network namespaces of deploy/hosts.sh (root only; skip elsewhere saying why),
# packet captures with tcpdump (domains 95 .. 99).
add_executable(skein_hosts_tests test_dds_hosts.cpp test_dds_link_faults.cpp)
target_link_libraries(skein_hosts_tests PRIVATE skein_results skein::common skein::process GTest::gtest_main
  nlohmann_json::nlohmann_json)
target_compile_definitions(skein_hosts_tests PRIVATE
  SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SKEIN_BIN_DIR="$<TARGET_FILE_DIR:skein-ground>")
add_dependencies(skein_hosts_tests skein-ground skein-agent skein-sim)
gtest_discover_tests(skein_hosts_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 240 LABELS "integration;hosts")

# The soak's quick mode (deploy/soak.sh --quick: 3 minutes of mission time in realtime x20, one
# agent killed and restarted, about 20 s): the run completes, no collision, the kill recovered.
add_test(NAME Soak.quick
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/soak.sh --quick --domain 66 --bin $<TARGET_FILE_DIR:skein-ground>
                 --out ${CMAKE_CURRENT_BINARY_DIR}/soak_quick)
set_tests_properties(Soak.quick PROPERTIES TIMEOUT 120 LABELS integration)
