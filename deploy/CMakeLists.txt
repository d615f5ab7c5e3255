# deploy/: the launcher `shoal` (set-up is the bash script deploy/shoal, which hands over to it).
file(GLOB SHOAL_LAUNCHER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(SHOAL_LAUNCHER_SOURCES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_library(shoal_deploy_lib STATIC ${SHOAL_LAUNCHER_SOURCES})
  target_include_directories(shoal_deploy_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(shoal_deploy_lib PUBLIC shoal_common_dds shoal_comms_emulator_lib CLI11::CLI11)
  # The inprocess engine composes the components' pure cores.
  target_link_libraries(shoal_deploy_lib PUBLIC shoal_physics_server_lib shoal_vehicle_agent_lib shoal_rosv_agent_lib)
  # `shoal tune` (issue 12) runs the ANN tuner's pipeline.
  target_link_libraries(shoal_deploy_lib PUBLIC shoal_ann_tuner_lib)

  add_executable(shoal main.cpp)
  target_link_libraries(shoal PRIVATE shoal_deploy_lib)
endif()

# The C example subscriber of the monitoring publication (docs/topics.md).
add_subdirectory(examples)
