# Integration tests: whole processes over DDS on loopback, each with a ctest label and timeout.

# The lockstep probe (leader + followers) used by the foundation's tests and benchmark.
foreach(role leader follower)
  add_executable(shoal-test-${role} lockstep/${role}.cpp)
  target_link_libraries(shoal-test-${role} PRIVATE shoal_common_dds)
  target_include_directories(shoal-test-${role} PRIVATE lockstep)
endforeach()

# shoal_integration_test(NAME COMMAND... [TIMEOUT s]): labelled `integration`, run alone
# (RUN_SERIAL) so that timing-sensitive checks do not share the two cores with other tests.
function(shoal_integration_test name timeout)
  add_test(NAME integration.${name} COMMAND ${ARGN})
  set_tests_properties(integration.${name} PROPERTIES LABELS integration TIMEOUT ${timeout} RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77 ENVIRONMENT "CYCLONEDDS_URI=file://${SHOAL_DDS_CONFIG}")
endfunction()

shoal_integration_test(dds_loopback_only 120
  bash ${CMAKE_CURRENT_SOURCE_DIR}/dds_loopback_only.sh ${CMAKE_BINARY_DIR}/bin ${SHOAL_DDS_CONFIG})
