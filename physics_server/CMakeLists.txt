# physics_server/: the world (DESIGN.md, "Processes": shoal-physics).
#   shoal_physics_server_lib      the pure core (no DDS): World (Bullet multibody I-AUVs, object,
#                                 obstacles, ROSV, hydrodynamics, thrusters, joint drives),
#                                 sensors, PhysicsCore (one lockstep tick, the run records)
#   shoal_physics_server_process  the DDS shell (process/): start gate, barriers, samples <-> core
#   shoal-physics                 a thin main() over both
# A new source file needs no edit here.
file(GLOB SHOAL_PHYSICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_physics_server_lib STATIC ${SHOAL_PHYSICS_SOURCES})
target_include_directories(shoal_physics_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet's headers are system headers: their warnings are not ours.
target_include_directories(shoal_physics_server_lib SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(shoal_physics_server_lib PUBLIC shoal_common PkgConfig::BULLET)

file(GLOB SHOAL_PHYSICS_PROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/process/src/*.cpp)
add_library(shoal_physics_server_process STATIC ${SHOAL_PHYSICS_PROCESS_SOURCES})
target_include_directories(shoal_physics_server_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/process/include)
target_link_libraries(shoal_physics_server_process PUBLIC shoal_physics_server_lib shoal_common_dds)

add_executable(shoal-physics main.cpp)
target_link_libraries(shoal-physics PRIVATE shoal_physics_server_process)
