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

# Vehicle agent controller step per tick (issue 4; target < 20 µs per vehicle per tick).
if(TARGET shoal_vehicle_agent_lib)
  add_executable(vehicle_step_bench vehicle_step_bench.cpp)
  target_link_libraries(vehicle_step_bench PRIVATE shoal_vehicle_agent_lib benchmark::benchmark)
  add_test(NAME bench.vehicle_step COMMAND vehicle_step_bench --benchmark_min_time=0.5)
  set_tests_properties(bench.vehicle_step PROPERTIES LABELS bench TIMEOUT 120 RUN_SERIAL TRUE)
endif()

# Physics alone: wall time per simulated second, default 4-vehicle scene (issue 3; target >= 50x).
if(TARGET shoal_physics_server_lib)
  add_executable(physics_step_bench physics_step_bench.cpp)
  target_link_libraries(physics_step_bench PRIVATE shoal_physics_server_lib benchmark::benchmark)
  add_test(NAME bench.physics_step COMMAND physics_step_bench)
  set_tests_properties(bench.physics_step PROPERTIES LABELS bench TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# The paper scenario end to end (issue 6): real-time factor in inprocess (one core) and
# lockstep (both cores), the lockstep overhead per tick, peak RSS of every process. The suite
# runs 20 simulated seconds so it keeps working; docs/performance.md gives the 120 s figures.
if(TARGET shoal)
  add_test(NAME bench.mission COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mission_bench.sh ${CMAKE_BINARY_DIR}/bin 20)
  set_tests_properties(bench.mission PROPERTIES LABELS bench TIMEOUT 300 RUN_SERIAL TRUE
    ENVIRONMENT "CYCLONEDDS_URI=file://${SHOAL_DDS_CONFIG}")
endif()

# shoal-comms over DDS on loopback: frames per second through the process, lockstep, five
# agents sending MAX_FRAMES_PER_OUTPUT frames a tick (issue 5; target >= 10,000 frames/s).
if(TARGET shoal-comms)
  add_executable(comms_process_bench comms_process_bench.cpp)
  target_link_libraries(comms_process_bench PRIVATE shoal_test_support shoal_common_dds CLI11::CLI11)
  add_dependencies(comms_process_bench shoal-comms)
  add_test(NAME bench.comms_process COMMAND comms_process_bench)
  set_tests_properties(bench.comms_process PROPERTIES LABELS bench TIMEOUT 300 RUN_SERIAL TRUE
    ENVIRONMENT "CYCLONEDDS_URI=file://${SHOAL_DDS_CONFIG}")
endif()

# The ANN tuner's surrogate (issue 12): exhaustive search of the 4^10 grid on 1 and 2 threads
# (target <= 1 s on 2 cores), one surrogate evaluation (Eigen and fann_run).
if(TARGET shoal_ann_tuner_lib)
  add_executable(tuner_bench tuner_bench.cpp)
  target_link_libraries(tuner_bench PRIVATE shoal_ann_tuner_lib benchmark::benchmark)
  add_test(NAME bench.tuner COMMAND tuner_bench --benchmark_min_time=0.5)
  set_tests_properties(bench.tuner PROPERTIES LABELS bench TIMEOUT 120 RUN_SERIAL TRUE)
endif()
# Runs per hour through `shoal sweep`, local and through a single-node Slurm started by the
# bench (issue 14). The suite runs 2 runs of 20 s; docs/performance.md gives the paper runs.
if(TARGET shoal)
  add_test(NAME bench.sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_bench.sh ${CMAKE_BINARY_DIR}/bin 2 20)
  set_tests_properties(bench.sweep PROPERTIES LABELS bench TIMEOUT 300 RUN_SERIAL TRUE
    ENVIRONMENT "CYCLONEDDS_URI=file://${SHOAL_DDS_CONFIG}")
endif()

# The supervisor's exit detection (issue 15: a SIGKILLed child seen within 300 ms): 20 trials,
# p50 and p99 printed for docs/reliability.md.
if(TARGET shoal_deploy_lib)
  add_executable(exit_detection_bench exit_detection_bench.cpp)
  target_link_libraries(exit_detection_bench PRIVATE shoal_deploy_lib shoal_test_support)
  add_test(NAME bench.exit_detection COMMAND exit_detection_bench)
  set_tests_properties(bench.exit_detection PROPERTIES LABELS bench TIMEOUT 120)
endif()

# What the WriterGuard adds per lockstep sample (issue 15), against a write and take over DDS.
add_executable(admission_bench admission_bench.cpp)
target_link_libraries(admission_bench PRIVATE shoal_common_dds benchmark::benchmark)
add_test(NAME bench.admission COMMAND admission_bench --benchmark_min_time=0.5)
set_tests_properties(bench.admission PROPERTIES LABELS bench TIMEOUT 120 RUN_SERIAL TRUE
  ENVIRONMENT "CYCLONEDDS_URI=file://${SHOAL_DDS_CONFIG}")
