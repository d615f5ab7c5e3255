# comms_emulator/: the acoustic channel (DESIGN.md, "Acoustic channel").
#   shoal_comms_emulator_lib  the pure core: AcousticChannel (step(k, inputs) -> outputs), loss
#                             models, faults, TDMA helpers, comms.csv rows. No DDS.
# The process shell (shoal-comms) comes with the DDS side of the issue.
file(GLOB SHOAL_COMMS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_comms_emulator_lib STATIC ${SHOAL_COMMS_SOURCES})
target_include_directories(shoal_comms_emulator_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shoal_comms_emulator_lib PUBLIC shoal_common)
