cmake_minimum_required(VERSION 3.22)
project(shoal VERSION 0.1.0 LANGUAGES C CXX)

# C++20, Release unless told otherwise, warnings on everywhere.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)
# deploy/shoal test --sanitize: AddressSanitizer and UndefinedBehaviorSanitizer, in a build
# folder of their own (build-sanitize); any report aborts the process, so a test fails on it.
option(SHOAL_SANITIZE "build with ASan and UBSan" OFF)
if(SHOAL_SANITIZE)
  add_compile_options(-O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Every dependency is a Debian package installed by deploy/shoal setup.
find_package(CycloneDDS REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
# Bullet: the double-precision build only (DESIGN.md, "Bullet notes"); a plain
# find_package(Bullet) silently gives the single-precision libraries.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

# Where the tests find the project's own files (configs, manifests, scenarios).
set(SHOAL_SOURCE_DIR ${CMAKE_SOURCE_DIR})
set(SHOAL_DDS_CONFIG ${CMAKE_SOURCE_DIR}/deploy/cyclonedds-loopback.xml)

enable_testing()

add_subdirectory(idl)
add_subdirectory(common)
foreach(component physics_server vehicle_agent rosv_agent comms_emulator ann_tuner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
add_subdirectory(deploy)
add_subdirectory(tests)
