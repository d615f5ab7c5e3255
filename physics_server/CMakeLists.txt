# physics_server/: the world (Bullet multibody I-AUVs, object, hydrodynamics, thrusters, joint
# drives) as a pure core without DDS. The `shoal-physics` process will be a thin shell around it.
file(GLOB SHOAL_PHYSICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_physics_server_lib STATIC ${SHOAL_PHYSICS_SOURCES})
target_include_directories(shoal_physics_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet's headers are system headers: their warnings are not ours.
target_include_directories(shoal_physics_server_lib SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(shoal_physics_server_lib PUBLIC shoal_common PkgConfig::BULLET)
target_link_libraries(shoal_physics_server_lib PUBLIC shoal_comms_emulator_lib)
