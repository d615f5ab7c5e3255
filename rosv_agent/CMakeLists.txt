# rosv_agent/: the surface vehicle (DESIGN.md, "Processes": shoal-rosv). The library holds the
# pure core (no DDS): RosvAgent, step(k, inputs) -> outputs. The process shell (shoal-rosv)
# comes with the DDS side of the issue. A new source file needs no edit here.
# It links the comms library for the TDMA helpers and the ModemFrame / Delivery structs the
# channel core takes, so both sides of the channel share one definition.
file(GLOB SHOAL_ROSV_AGENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_rosv_agent_lib STATIC ${SHOAL_ROSV_AGENT_SOURCES})
target_include_directories(shoal_rosv_agent_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shoal_rosv_agent_lib PUBLIC shoal_common shoal_comms_emulator_lib)
