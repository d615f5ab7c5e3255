# comms_emulator/: the acoustic channel (DESIGN.md, "Acoustic channel").
#   shoal_comms_emulator_lib      the pure core: AcousticChannel (step(k, inputs) -> outputs),
#                                 loss models, faults, comms.csv rows. No DDS. (TDMA, random
#                                 streams, nodes, modem frames and profiles: common/acoustic/.)
#   shoal_comms_emulator_process  the DDS shell around the core (process/): lockstep barriers,
#                                 start gate, ModemDeliveries, FaultCommand/FaultEvent.
#   shoal-comms                   the process: main.cpp, options and scenario, then the shell.
file(GLOB SHOAL_COMMS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_comms_emulator_lib STATIC ${SHOAL_COMMS_SOURCES})
target_include_directories(shoal_comms_emulator_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shoal_comms_emulator_lib PUBLIC shoal_common)

file(GLOB SHOAL_COMMS_PROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/process/src/*.cpp)
add_library(shoal_comms_emulator_process STATIC ${SHOAL_COMMS_PROCESS_SOURCES})
target_include_directories(shoal_comms_emulator_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/process/include)
target_link_libraries(shoal_comms_emulator_process PUBLIC shoal_comms_emulator_lib shoal_common_dds)

add_executable(shoal-comms main.cpp)
target_link_libraries(shoal-comms PRIVATE shoal_comms_emulator_process shoal_comms_emulator_lib shoal_common_dds)
