# common/: shared code. Two libraries so that pure cores never pull in DDS:
#   shoal_common      scenario, codec, kinematics, allocator, recorder, logging, and the
#                     acoustic basics every component shares (src/acoustic/: nodes, TDMA,
#                     random streams, modem profiles and air time; no DDS)
#   shoal_common_dds  the Cyclone DDS wrapper, lockstep barrier and start gate, modem codec
# Sources are picked up per folder so that a new file needs no edit here.
file(GLOB SHOAL_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/acoustic/*.cpp)
add_library(shoal_common STATIC ${SHOAL_COMMON_SOURCES})
target_include_directories(shoal_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shoal_common PUBLIC Eigen3::Eigen spdlog::spdlog yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
target_compile_definitions(shoal_common PUBLIC SHOAL_VERSION="${PROJECT_VERSION}")

file(GLOB SHOAL_COMMON_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/dds/*.cpp)
add_library(shoal_common_dds STATIC ${SHOAL_COMMON_DDS_SOURCES})
target_link_libraries(shoal_common_dds PUBLIC shoal_common shoal_idl CycloneDDS::ddsc)
# Cyclone's DDS Security plugins (docs/security.md): Debian installs them beside libddsc, under
# its package's own folder; a participant loads them by full path.
find_path(SHOAL_DDS_SECURITY_PLUGIN_DIR libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/x86_64-linux-gnu/libddsc0debian
  NO_DEFAULT_PATH REQUIRED)
target_compile_definitions(shoal_common_dds PRIVATE SHOAL_DDS_SECURITY_PLUGIN_DIR="${SHOAL_DDS_SECURITY_PLUGIN_DIR}")

# The loopback DDS configuration, compiled in: a shoal process started without
# CYCLONEDDS_URI still stays on loopback (DESIGN.md, "DDS rules").
file(READ ${CMAKE_SOURCE_DIR}/deploy/cyclonedds-loopback.xml SHOAL_LOOPBACK_XML)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/loopback_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/shoal/common/loopback_config.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/deploy/cyclonedds-loopback.xml)
target_include_directories(shoal_common_dds PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
