# vehicle_agent/: one I-AUV's brain.
#   shoal_vehicle_agent_lib      the pure cores (no DDS): potentials, localisation, the agent's
#                                step core, and the user diagnostics (eval-potentials, eval-fk)
#   shoal_vehicle_agent_process  the DDS shell (process/): barriers, start gate, samples <-> core
#   shoal-vehicle                a thin main() over both
# A new source file needs no edit here.
file(GLOB SHOAL_VEHICLE_AGENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_vehicle_agent_lib STATIC ${SHOAL_VEHICLE_AGENT_SOURCES})
target_include_directories(shoal_vehicle_agent_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The TDMA schedule and the modem frame types come from common/ (shoal/common/acoustic/).
target_link_libraries(shoal_vehicle_agent_lib PUBLIC shoal_common)

file(GLOB SHOAL_VEHICLE_PROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/process/src/*.cpp)
add_library(shoal_vehicle_agent_process STATIC ${SHOAL_VEHICLE_PROCESS_SOURCES})
target_include_directories(shoal_vehicle_agent_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/process/include)
# The channel's process library brings the modem-frame conversions both agents share.
target_link_libraries(shoal_vehicle_agent_process PUBLIC shoal_vehicle_agent_lib shoal_common_dds)

add_executable(shoal-vehicle main.cpp)
target_link_libraries(shoal-vehicle PRIVATE shoal_vehicle_agent_process)
