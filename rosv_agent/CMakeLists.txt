# rosv_agent/: the surface vehicle (DESIGN.md, "Processes": shoal-rosv).
#   shoal_rosv_agent_lib      the pure core (no DDS): RosvAgent, step(k, inputs) -> outputs
#   shoal_rosv_agent_process  the DDS shell (process/): barriers, start gate, samples <-> core
#   shoal-rosv                a thin main() over both
# A new source file needs no edit here.
# The TDMA helpers and the ModemFrame / Delivery structs come from common/
# (shoal/common/acoustic/), which the channel core shares: one definition on both sides.
file(GLOB SHOAL_ROSV_AGENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_rosv_agent_lib STATIC ${SHOAL_ROSV_AGENT_SOURCES})
target_include_directories(shoal_rosv_agent_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shoal_rosv_agent_lib PUBLIC shoal_common)

# The channel's process library brings the modem-frame conversions both agents share.
file(GLOB SHOAL_ROSV_PROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/process/src/*.cpp)
add_library(shoal_rosv_agent_process STATIC ${SHOAL_ROSV_PROCESS_SOURCES})
target_include_directories(shoal_rosv_agent_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/process/include)
target_link_libraries(shoal_rosv_agent_process PUBLIC shoal_rosv_agent_lib shoal_common_dds)

add_executable(shoal-rosv main.cpp)
target_link_libraries(shoal-rosv PRIVATE shoal_rosv_agent_process)
