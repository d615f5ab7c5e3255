# Tests mirror the source tree: tests/unit/<component>/<name>_test.cpp is one executable,
# labelled `unit`; integration tests are listed in tests/integration with label and timeout.
include(GoogleTest)

add_library(shoal_test_support STATIC support/test_support.cpp)
target_include_directories(shoal_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(shoal_test_support PUBLIC shoal_common GTest::gtest)
target_compile_definitions(shoal_test_support PUBLIC
  SHOAL_SOURCE_DIR="${SHOAL_SOURCE_DIR}"
  SHOAL_BINARY_DIR="${CMAKE_BINARY_DIR}"
  SHOAL_DDS_CONFIG="${SHOAL_DDS_CONFIG}")

# shoal_unit_tests(<component dir> <libraries...>): one ctest per *_test.cpp file.
function(shoal_unit_tests component)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${component}/*_test.cpp)
  foreach(source ${sources})
    get_filename_component(name ${source} NAME_WE)
    set(target ${component}_${name})
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE ${ARGN} shoal_test_support GTest::gtest_main)
    add_test(NAME unit.${component}.${name} COMMAND ${target})
    set_tests_properties(unit.${component}.${name} PROPERTIES LABELS unit TIMEOUT 120
      ENVIRONMENT "CYCLONEDDS_URI=file://${SHOAL_DDS_CONFIG}")
  endforeach()
endfunction()

# The physics' test controller (feed-forward plus PD on formation and track, issue 3), for the
# carry tests; shoal_<component>_test_libs lists what a component's tests link beyond its library.
if(TARGET shoal_physics_server_lib)
  add_library(shoal_test_controller STATIC support/carry_controller.cpp)
  target_include_directories(shoal_test_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(shoal_test_controller PUBLIC shoal_physics_server_lib)
  set(shoal_physics_server_test_libs shoal_test_controller)
endif()

shoal_unit_tests(common shoal_common_dds)
foreach(component physics_server vehicle_agent rosv_agent comms_emulator ann_tuner deploy)
  if(TARGET shoal_${component}_lib AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${component})
    shoal_unit_tests(${component} shoal_${component}_lib ${shoal_${component}_test_libs})
  endif()
endforeach()

# The launcher's CLI tests exec the built `shoal`.
foreach(cli_test deploy_launcher_cli_test deploy_fault_command_test)
  if(TARGET ${cli_test})
    add_dependencies(${cli_test} shoal)
  endif()
endforeach()
# The tuner's CLI test execs the built `shoal-tuner`.
if(TARGET ann_tuner_cli_test)
  add_dependencies(ann_tuner_cli_test shoal-tuner)
endif()

# The report tool (deploy/report/, Python with Debian's matplotlib) has its own unittest.
add_test(NAME unit.deploy.report_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/unit/deploy/report_test.py)
set_tests_properties(unit.deploy.report_test PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME unit.ann_tuner.plot_sweep_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/unit/ann_tuner/plot_sweep_test.py)
set_tests_properties(unit.ann_tuner.plot_sweep_test PROPERTIES LABELS unit TIMEOUT 120)
# The DDS Security set-up (deploy/security/, Python over Debian's openssl; issue 16).
add_test(NAME unit.deploy.security_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/unit/deploy/security_test.py)
set_tests_properties(unit.deploy.security_test PROPERTIES LABELS unit TIMEOUT 120)

add_subdirectory(integration)
add_subdirectory(fuzz)
# The benchmarks measure the plain build; the sanitizer build (SHOAL_SANITIZE) leaves them out.
if(NOT SHOAL_SANITIZE)
  add_subdirectory(bench)
endif()
