# ann_tuner/: the paper's parameter optimisation (issue 12).
#   shoal_ann_tuner_lib  the pure core (no DDS): Table 3's parameter space, the design of
#                        experiments, datasets, the FANN surrogate and its training, the
#                        exhaustive search, Sobol indices, NLopt, and the campaign runner that
#                        executes `shoal run` once per parameter vector
#   shoal-tuner          a thin main() over it: design, train, predict, search, sensitivity
# A new source file needs no edit here.
# FANN: link the double-precision library (doublefann) only; fann.pc names libfann (float).
find_library(SHOAL_DOUBLEFANN_LIBRARY NAMES doublefann REQUIRED)
find_path(SHOAL_DOUBLEFANN_INCLUDE_DIR NAMES doublefann.h REQUIRED)
# NLopt's C++ build (libnlopt-cxx-dev) installs its config under cmake/nlopt_cxx/ with the
# package name NLopt, beside the C library's cmake/nlopt/: look there only.
find_package(NLopt REQUIRED CONFIG PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx NO_DEFAULT_PATH)

file(GLOB SHOAL_ANN_TUNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shoal_ann_tuner_lib STATIC ${SHOAL_ANN_TUNER_SOURCES})
target_include_directories(shoal_ann_tuner_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(shoal_ann_tuner_lib SYSTEM PRIVATE ${SHOAL_DOUBLEFANN_INCLUDE_DIR})
target_link_libraries(shoal_ann_tuner_lib
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE ${SHOAL_DOUBLEFANN_LIBRARY} NLopt::nlopt_cxx shoal_common)  # common: run_python_script
# Where the plot script lives, for the pipeline's report (overridable by $SHOAL_SOURCE_DIR).
target_compile_definitions(shoal_ann_tuner_lib PRIVATE SHOAL_ANN_TUNER_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(shoal-tuner main.cpp)
target_link_libraries(shoal-tuner PRIVATE shoal_ann_tuner_lib CLI11::CLI11)
