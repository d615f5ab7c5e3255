# Benchmarks print their figures (docs/performance.md says how each was run); they assert
# nothing about speed. Labelled `bench`, run alone.
add_test(NAME bench.barrier_roundtrip COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/barrier_roundtrip.sh ${CMAKE_BINARY_DIR}/bin 2000)
set_tests_properties(bench.barrier_roundtrip PROPERTIES LABELS bench TIMEOUT 120 RUN_SERIAL TRUE
  ENVIRONMENT "CYCLONEDDS_URI=file://${SHOAL_DDS_CONFIG}")
