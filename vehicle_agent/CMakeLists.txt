# vehicle_agent/: one I-AUV's brain. The library holds the pure cores (no DDS) and the user
# diagnostics; shoal-vehicle is a thin main() over it. A new source file needs no edit here.
file(GLOB SHOAL_VEHICLE_AGENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_vehicle_agent_lib STATIC ${SHOAL_VEHICLE_AGENT_SOURCES})
target_include_directories(shoal_vehicle_agent_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The channel library brings the TDMA schedule and the modem frame types the agent shares.
target_link_libraries(shoal_vehicle_agent_lib PUBLIC shoal_common shoal_comms_emulator_lib)

add_executable(shoal-vehicle main.cpp)
target_link_libraries(shoal-vehicle PRIVATE shoal_vehicle_agent_lib)
