# Integration tests: whole processes over DDS on loopback, each with a ctest label and timeout.

# The lockstep probe (leader + followers) used by the foundation's tests and benchmark.
foreach(role leader follower)
  add_executable(shoal-test-${role} lockstep/${role}.cpp)
  target_link_libraries(shoal-test-${role} PRIVATE shoal_common_dds)
  target_include_directories(shoal-test-${role} PRIVATE lockstep)
endforeach()
