# libFuzzer targets, built when SKEIN_FUZZ (a clang build, see the top-level CMakeLists):
#   skein_fuzz_scenario   the scenario loader (YAML text)
#   skein_fuzz_qos        the QoS profile reader (a --qos communication model, XML text)
#   skein_fuzz_transport  the transport profile reader (a --dds participant profile, XML text)
#   skein_fuzz_samples    the checks of every received message type (CDR bytes, samples.hpp)
# (xml.dict: the profiles' words, which libFuzzer cannot learn from the uninstrumented Fast DDS)
# and, in every build, the Fuzz.* tests that run each for a fixed number of inputs on its corpus:
# the repository's own files, the inputs kept from longer runs (corpus/<target>/), and for the
# samples the ones skein_fuzz_sample_corpus writes at build time.
if(SKEIN_FUZZ)
  function(skein_fuzzer name)
    add_executable(${name} ${ARGN})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${name} PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endfunction()
  skein_fuzzer(skein_fuzz_scenario fuzz_scenario.cpp)
  target_link_libraries(skein_fuzz_scenario PRIVATE skein::common)
  set(skein_fuzzers skein_fuzz_scenario)
  if(SKEIN_WITH_DDS)
    skein_fuzzer(skein_fuzz_qos fuzz_qos.cpp)
    skein_fuzzer(skein_fuzz_transport fuzz_transport.cpp)
    skein_fuzzer(skein_fuzz_samples fuzz_samples.cpp)
    foreach(f skein_fuzz_qos skein_fuzz_transport skein_fuzz_samples)
      target_link_libraries(${f} PRIVATE skein::dds)
    endforeach()
    add_executable(skein_fuzz_sample_corpus sample_corpus.cpp)
    target_link_libraries(skein_fuzz_sample_corpus PRIVATE skein::dds)
    target_compile_definitions(skein_fuzz_sample_corpus PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    set(seeds ${CMAKE_CURRENT_BINARY_DIR}/corpus/samples)
    add_custom_command(OUTPUT ${seeds}/.written
      COMMAND skein_fuzz_sample_corpus ${seeds}
      COMMAND ${CMAKE_COMMAND} -E touch ${seeds}/.written
      DEPENDS skein_fuzz_sample_corpus ${PROJECT_SOURCE_DIR}/deploy/scenarios/paper_arrow.yaml
      COMMENT "writing the received-sample seed corpus")
    add_custom_target(skein_fuzz_sample_seeds DEPENDS ${seeds}/.written)
    list(APPEND skein_fuzzers skein_fuzz_qos skein_fuzz_transport skein_fuzz_samples skein_fuzz_sample_seeds)
  endif()
  add_custom_target(skein_fuzzers)  # what deploy/setup.sh builds in the clang build dir
  add_dependencies(skein_fuzzers ${skein_fuzzers})
endif()

# The bounded runs. Without the clang build they fail under CI=true and are skipped elsewhere.
if(SKEIN_FUZZ)
  set(fuzz_build ${CMAKE_BINARY_DIR})
else()
  set(SKEIN_FUZZ_DIR "${CMAKE_BINARY_DIR}-fuzz" CACHE PATH "The clang build (SKEIN_FUZZ) whose fuzzers ctest runs")
  set(fuzz_build ${SKEIN_FUZZ_DIR})
endif()
set(here ${CMAKE_CURRENT_SOURCE_DIR})
function(skein_fuzz_test name runs)
  add_test(NAME Fuzz.${name}
           COMMAND ${here}/run_fuzzer.sh ${fuzz_build}/bin/skein_fuzz_${name} ${runs}
                   ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name} ${here}/corpus/${name} ${ARGN})
  set_tests_properties(Fuzz.${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endfunction()
# Inputs per run, for about 10 s each on one idle core (a QoS file loads two XML files per input).
skein_fuzz_test(scenario 500 ${PROJECT_SOURCE_DIR}/deploy/scenarios)
if(SKEIN_WITH_DDS)
  skein_fuzz_test(qos 200 -dict=${here}/xml.dict ${PROJECT_SOURCE_DIR}/deploy/qos)
  skein_fuzz_test(transport 1500 -dict=${here}/xml.dict ${PROJECT_SOURCE_DIR}/deploy/dds)
  skein_fuzz_test(samples 50000 ${fuzz_build}/tests/fuzz/corpus/samples)
endif()
