# Benchmarks print their figures (docs/performance.md says how each was run); they assert
# nothing about speed. Labelled `bench`, run alone.
add_test(NAME bench.barrier_roundtrip COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/barrier_roundtrip.sh ${CMAKE_BINARY_DIR}/bin 2000)
set_tests_properties(bench.barrier_roundtrip PROPERTIES LABELS bench TIMEOUT 120 RUN_SERIAL TRUE
  ENVIRONMENT "CYCLONEDDS_URI=file://${SHOAL_DDS_CONFIG}")

# Acoustic channel core in-process: (frame, receiver) decisions per second (issue 5; target
# >= 1,000,000/s). Appended by the comms emulator.
if(TARGET shoal_comms_emulator_lib)
  add_executable(comms_channel_bench comms_channel_bench.cpp)
  target_link_libraries(comms_channel_bench PRIVATE shoal_comms_emulator_lib benchmark::benchmark)
  add_test(NAME bench.comms_channel COMMAND comms_channel_bench --benchmark_min_time=0.5)
  set_tests_properties(bench.comms_channel PROPERTIES LABELS bench TIMEOUT 120 RUN_SERIAL TRUE)
endif()
