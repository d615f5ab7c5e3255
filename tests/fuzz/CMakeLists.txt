# Fuzz targets (issue 15, "Fuzzing"; tests/fuzz/README.md). Four inputs that come from outside
# the swarm's own code: a scenario file, a modem payload, a DDS sample, eval-potentials' stdin.
#   - The sanitizer build with clang (deploy/shoal test --sanitize) links each target with
#     libFuzzer and runs it for a bounded, seeded number of inputs from the seed corpus in
#     corpus/<target>/ and every saved crash in regressions/<target>/ (ctest label `fuzz`);
#     the code it exercises is built with coverage instrumentation.
#   - Any other build links the same target with replay_main.cpp, which runs the corpus and
#     the regressions once each (label `unit`), so every crash ever found stays a test in the
#     plain pass too.
set(SHOAL_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})
if(SHOAL_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(SHOAL_LIBFUZZER ON)
  # Coverage for the code under test, so that libFuzzer sees which inputs reach new branches.
  foreach(lib shoal_common shoal_common_dds shoal_vehicle_agent_lib)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
else()
  set(SHOAL_LIBFUZZER OFF)
endif()

# shoal_fuzz_target(<name> RUNS <n> LIBS <libraries...> [SEEDS <more seed dirs...>]):
# shoal-fuzz-<name> from <name>_fuzz.cpp, fuzzed for n inputs.
function(shoal_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "RUNS" "LIBS;SEEDS")
  set(runs ${arg_RUNS})
  set(target shoal-fuzz-${name})
  set(seeds ${SHOAL_FUZZ_DIR}/corpus/${name})
  set(regressions ${SHOAL_FUZZ_DIR}/regressions/${name})
  if(SHOAL_LIBFUZZER)
    add_executable(${target} ${name}_fuzz.cpp)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz.${name} COMMAND bash ${SHOAL_FUZZ_DIR}/run_fuzz.sh
      $<TARGET_FILE:${target}> ${CMAKE_BINARY_DIR}/fuzz/${name} ${runs} ${seeds} ${regressions} ${arg_SEEDS})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
  else()
    add_executable(${target} ${name}_fuzz.cpp replay_main.cpp)
    add_test(NAME unit.fuzz.${name}_replay COMMAND bash ${SHOAL_FUZZ_DIR}/run_fuzz.sh
      $<TARGET_FILE:${target}> ${CMAKE_BINARY_DIR}/fuzz/${name} replay ${seeds} ${regressions} ${arg_SEEDS})
    set_tests_properties(unit.fuzz.${name}_replay PROPERTIES LABELS unit TIMEOUT 120)
  endif()
  target_include_directories(${target} PRIVATE ${SHOAL_FUZZ_DIR})
  target_link_libraries(${target} PRIVATE ${arg_LIBS})
endfunction()

# The scenario target also starts from the shipped scenarios.
shoal_fuzz_target(scenario RUNS 20000 LIBS shoal_common SEEDS ${CMAKE_SOURCE_DIR}/deploy/scenarios)
shoal_fuzz_target(modem_frame RUNS 2000000 LIBS shoal_common)
shoal_fuzz_target(dds_sample RUNS 2000000 LIBS shoal_common_dds)
shoal_fuzz_target(eval_potentials RUNS 300000 LIBS shoal_vehicle_agent_lib)

# The binary seeds are what the real encoders write today (seed_writer.cpp).
add_executable(shoal-fuzz-seeds seed_writer.cpp)
target_include_directories(shoal-fuzz-seeds PRIVATE ${SHOAL_FUZZ_DIR})
target_link_libraries(shoal-fuzz-seeds PRIVATE shoal_common_dds)
add_test(NAME unit.fuzz.seeds_current COMMAND bash -c
  "rm -rf \"$1\" && \"$0\" \"$1\" && diff -r \"$1/modem_frame\" \"$2/modem_frame\" && diff -r \"$1/dds_sample\" \"$2/dds_sample\""
  $<TARGET_FILE:shoal-fuzz-seeds> ${CMAKE_BINARY_DIR}/fuzz/seeds ${SHOAL_FUZZ_DIR}/corpus)
set_tests_properties(unit.fuzz.seeds_current PROPERTIES LABELS unit TIMEOUT 60)
