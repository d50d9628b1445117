find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)

# support/: the fixtures the tests of every folder share.
add_library(skein_test_support INTERFACE)
target_include_directories(skein_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(skein_unit_tests
  model/test_vehicle.cpp
  model/test_reference.cpp
  controller/test_penalties.cpp
  controller/test_neighbour.cpp
  controller/test_delay_model.cpp
  controller/test_nmpc.cpp
  controller/test_moving_obstacle.cpp
  scenario/test_scenario.cpp
  scenario/test_scenario_validation.cpp
  scenario/test_initial_states.cpp
  controller/test_params_table.cpp
  scenario/test_scenario_ranges.cpp
  safety/test_start_feasibility.cpp
  safety/test_safety.cpp
  safety/test_moving_escapes.cpp
  safety/test_start_manoeuvre.cpp
  safety/test_safe_controller.cpp
  safety/test_formup_guide.cpp
  safety/test_arrival_envelope.cpp
  safety/test_escape_side.cpp
  eval/test_metrics.cpp
  eval/test_plan_latency.cpp
  eval/test_metrics_text.cpp
  eval/test_metrics_continuous.cpp
  scenario/test_obstacle_schedule.cpp
  scenario/test_scenario_families.cpp
  scenario/test_formation_groups.cpp
  eval/test_feasibility_verdict.cpp
  agent/test_agent_session.cpp
  agent/test_agent_session_end.cpp
  groundstation/test_run_monitor.cpp
  groundstation/test_run_monitor_end.cpp
  groundstation/test_identity_ground.cpp
  agent/test_identity_agent.cpp
  agent/test_origin_agent.cpp
  groundstation/test_origin_ground.cpp
  groundstation/test_run_monitor_rejoin.cpp
  groundstation/test_run_monitor_hosts.cpp
  agent/test_agent_rejoin.cpp
  protocol/test_identity.cpp
  uav/test_held_plan.cpp
  uav/test_disturbed_plant.cpp
  uav/test_wind_estimate.cpp
  groundstation/test_process.cpp
  groundstation/test_command_line.cpp
  groundstation/test_run_files.cpp
)
# skein_results: the run's files (run_files.hpp), streamed and replaced atomically.
target_link_libraries(skein_unit_tests PRIVATE skein::common skein::agent_session skein::monitor
                      skein::process skein_results skein_test_support GTest::gtest_main)
target_compile_definitions(skein_unit_tests PRIVATE
  SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# A ground station restarted with --resume: the agent's hold, the resumed monitor, the files read back.
target_sources(skein_unit_tests PRIVATE agent/test_agent_session_hold.cpp groundstation/test_run_monitor_resume.cpp
               groundstation/test_run_monitor_resume_realtime.cpp groundstation/test_run_resume.cpp)
# skein-fleet's fleet file and command lines (skein_fleet: pure, nothing is started).
target_sources(skein_unit_tests PRIVATE tools/test_fleet.cpp)
target_link_libraries(skein_unit_tests PRIVATE skein::fleet)
gtest_discover_tests(skein_unit_tests DISCOVERY_TIMEOUT 60)

# The LSQ subproblem of SLSQP against NLopt's original (the vendored C core is internal).
add_executable(skein_slsqp_tests controller/test_slsqp.cpp)
target_link_libraries(skein_slsqp_tests PRIVATE skein::common skein_slsqp_core skein_test_support GTest::gtest_main)
gtest_discover_tests(skein_slsqp_tests DISCOVERY_TIMEOUT 60)

# Heap allocations while solving (the allocator is interposed in this executable only).
add_executable(skein_allocation_tests eval/test_allocations.cpp)
target_link_libraries(skein_allocation_tests PRIVATE skein::common skein_allocation_counter skein_test_support GTest::gtest_main)
# The scenarios' folder: __FILE__ is relative under a compiler cache's base_dir, so not a way to it.
target_compile_definitions(skein_allocation_tests PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(skein_allocation_tests DISCOVERY_TIMEOUT 60)

add_executable(skein_scenario_tests eval/test_scenarios.cpp)
target_link_libraries(skein_scenario_tests PRIVATE skein::common skein_test_support GTest::gtest_main)
target_compile_definitions(skein_scenario_tests PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(skein_scenario_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The scenario generator of N UAVs (scale runs), the interaction filter on its scenarios, and
# skein-scenario. The CLI tests start the programs through skein::process (support/run_command.hpp).
add_executable(skein_generator_tests scenario/test_scenario_generator.cpp eval/test_interaction_filter.cpp tools/test_scenario_cli.cpp)
target_link_libraries(skein_generator_tests PRIVATE skein::common skein::process skein_test_support GTest::gtest_main)
target_compile_definitions(skein_generator_tests PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SKEIN_SCENARIO_BIN="$<TARGET_FILE:skein-scenario>")
add_dependencies(skein_generator_tests skein-scenario)
gtest_discover_tests(skein_generator_tests DISCOVERY_TIMEOUT 60)

add_executable(skein_cli_tests tools/test_cli.cpp tools/test_sim_moving_obstacle.cpp)
target_link_libraries(skein_cli_tests PRIVATE skein::common skein::process skein_test_support GTest::gtest_main
                      nlohmann_json::nlohmann_json)  # log_columns.hpp
target_compile_definitions(skein_cli_tests PRIVATE SKEIN_SIM_BIN="$<TARGET_FILE:skein-sim>"
  SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(skein_cli_tests skein-sim)
gtest_discover_tests(skein_cli_tests DISCOVERY_TIMEOUT 60)

# skein-sweep (Monte-Carlo campaigns) over skein-sim runs of paper_arrow.
add_executable(skein_sweep_tests tools/test_sweep.cpp tools/test_sweep_families.cpp)
target_link_libraries(skein_sweep_tests PRIVATE skein_results skein::process skein_test_support GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(skein_sweep_tests PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SKEIN_SWEEP_BIN="$<TARGET_FILE:skein-sweep>" SKEIN_SIM_BIN="$<TARGET_FILE:skein-sim>"
  SKEIN_SCENARIO_BIN="$<TARGET_FILE:skein-scenario>")
add_dependencies(skein_sweep_tests skein-sweep skein-sim skein-scenario)
gtest_discover_tests(skein_sweep_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Figures (drawn by gnuplot, read back with libpng) and the run report's verdicts on synthetic run
# data (groundstation/test_report.cpp reaches the report's internals, plot_internal.hpp).
find_package(PNG REQUIRED)
add_executable(skein_plot_tests groundstation/test_plots.cpp groundstation/test_report.cpp)
target_include_directories(skein_plot_tests PRIVATE ${PROJECT_SOURCE_DIR}/groundstation/results/src)
target_link_libraries(skein_plot_tests PRIVATE skein_results skein::process PNG::PNG skein_test_support GTest::gtest_main)
target_compile_options(skein_plot_tests PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(skein_plot_tests PRIVATE
  SKEIN_SIM_BIN="$<TARGET_FILE:skein-sim>"
  SKEIN_PLOT_BIN="$<TARGET_FILE:skein-plot>")
add_dependencies(skein_plot_tests skein-sim skein-plot)
gtest_discover_tests(skein_plot_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The distributed system: DDS conversions and the multi-process integration tests.
if(SKEIN_WITH_DDS)
  add_subdirectory(integration)
endif()

# The libFuzzer targets (built in a clang build) and their bounded runs (Fuzz.*, in every build).
add_subdirectory(fuzz)

# Safety campaigns in small, safe mode: skein-sweep over a seed range; every run must
# be free of collisions and obstacle incursions (--require-safe, exit 3 otherwise). The generated
# formation must also be formed by the end of every run. The paper scenarios' formation figure
# (runs formed by 150 s) is measured by deploy/safety_campaign.sh (docs/campaigns.md), not
# asserted here. Outcomes, not times.
set(SKEIN_SWEEP_OUT ${CMAKE_CURRENT_BINARY_DIR}/safety_sweeps)
foreach(sc paper_arrow paper_sharp_turn)
  add_test(NAME SafetySweep.${sc}_seeds_1_50
           COMMAND skein-sweep --scenario ${PROJECT_SOURCE_DIR}/deploy/scenarios/${sc}.yaml
                   --seeds 1..50 --jobs 2 --formed-by 150 --require-safe
                   --no-plots --quiet --out ${SKEIN_SWEEP_OUT}/${sc})
  set_tests_properties(SafetySweep.${sc}_seeds_1_50 PROPERTIES TIMEOUT 900 PROCESSORS 2)
endforeach()
add_test(NAME SafetySweep.v_n20_seeds_1_6
         COMMAND skein-sweep --scenario ${PROJECT_SOURCE_DIR}/deploy/scenarios/paper_arrow.yaml
                 --generate v --uavs 20 --seeds 1..6 --jobs 2 --require-safe --require-formed 100
                 --no-plots --quiet --out ${SKEIN_SWEEP_OUT}/v_n20)
set_tests_properties(SafetySweep.v_n20_seeds_1_6 PROPERTIES TIMEOUT 900 PROCESSORS 2)
# Wind and real links (issue 28): 15 m/s with moderate turbulence under degraded.xml (1 s +- 0.3 s
# latency, 20 % lost in 2 s bursts): every UAV formed by 150 s in >= 95 % of the runs. Safety is
# not asserted: it does not hold yet over 200 seeds (docs/campaigns.md, the links table's target
# rows) and is measured by deploy/link_campaign.sh, as obstacle_field's and moving's above.
add_test(NAME SafetySweep.paper_arrow_degraded_wind15_seeds_1_30
         COMMAND skein-sweep --scenario ${PROJECT_SOURCE_DIR}/deploy/scenarios/paper_arrow.yaml
                 --qos ${PROJECT_SOURCE_DIR}/deploy/qos/degraded.xml
                 --disturbance "{wind_mps: 15, wind_from_deg: 225, turbulence: moderate}"
                 --seeds 1..30 --jobs 2 --formed-by 150 --require-formed 95
                 --no-plots --quiet --out ${SKEIN_SWEEP_OUT}/paper_arrow_degraded_wind15)
set_tests_properties(SafetySweep.paper_arrow_degraded_wind15_seeds_1_30 PROPERTIES TIMEOUT 900 PROCESSORS 2)
# The hard-world families (issue 27) where safe mode holds: every run whose start and map-change
# states pass the start-feasibility test is free of collisions and incursions
# (--require-safe-feasible, exit 8 otherwise). obstacle_field and moving do not hold yet
# (docs/campaigns.md) and are measured by deploy/family_campaign.sh, not asserted here.
foreach(family large_obstacles popup tight_start head_on)
  add_test(NAME SafetySweep.${family}_seeds_1_30
           COMMAND skein-sweep --scenario ${PROJECT_SOURCE_DIR}/deploy/scenarios/paper_arrow.yaml
                   --family ${family} --seeds 1..30 --jobs 2 --require-safe-feasible
                   --no-plots --quiet --out ${SKEIN_SWEEP_OUT}/${family})
  set_tests_properties(SafetySweep.${family}_seeds_1_30 PROPERTIES TIMEOUT 900 PROCESSORS 2)
endforeach()

# The house rules (tools/check_layers.py: include layers, file and function sizes) over the
# tree, and that the checker finds a breach of each on a tiny tree of its own.
set(check_layers python3 ${PROJECT_SOURCE_DIR}/tools/check_layers.py)
add_test(NAME HouseRules.Layers COMMAND ${check_layers} layers)
add_test(NAME HouseRules.FileSizes COMMAND ${check_layers} sizes)
add_test(NAME HouseRules.FunctionSizes COMMAND ${check_layers} functions)
add_test(NAME HouseRules.CheckerFindsBreaches
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_check_layers.py)
# Every shipped XML file is well formed: Fast DDS reads some that are not (a "--" inside a
# comment), xmllint, Python and the user's editor do not.
file(GLOB_RECURSE skein_shipped_xml CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/deploy/*.xml)
add_test(NAME HouseRules.ShippedXmlIsWellFormed COMMAND xmllint --noout ${skein_shipped_xml})
set_tests_properties(HouseRules.Layers HouseRules.FileSizes HouseRules.FunctionSizes
                     HouseRules.CheckerFindsBreaches HouseRules.ShippedXmlIsWellFormed PROPERTIES TIMEOUT 60)

# The measurement tables of docs/ are the result files in docs/figures/, not numbers typed by hand.
add_test(NAME DocsTables.AreTheirResultFiles
         COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/docs_tables.py --check
                 --root ${PROJECT_SOURCE_DIR})
add_test(NAME DocsTables.CheckFindsANumberTypedByHand
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_docs_tables.py)
set_tests_properties(DocsTables.AreTheirResultFiles DocsTables.CheckFindsANumberTypedByHand
                     PROPERTIES TIMEOUT 60)
