# astrodeck::core — pure math and models: Eigen, OpenCV, ERFA and the standard library only.
# Never link Fast DDS or yaml-cpp here.
add_library(astrodeck_core
  src/frames.cpp
  src/camera.cpp
  src/config.cpp
  src/catalog.cpp
  src/time.cpp
  src/refraction.cpp
  src/apparent_place.cpp
  src/render.cpp
  src/extraction.cpp
  src/centroid_fit.cpp
  src/components.cpp
  src/scenario.cpp
  src/ship_motion.cpp
  src/simulator.cpp
  src/attitude.cpp
  src/identification.cpp
  src/pipeline.cpp
  src/sensor_run.cpp
  src/calibration.cpp
  src/dock_calibration.cpp
  src/angular_motion.cpp
  src/fusion.cpp
  src/cramer_rao.cpp
  src/head_alignment.cpp
  src/fusion_engine.cpp
  src/service_config.cpp
  src/earth_orientation.cpp
)
add_library(astrodeck::core ALIAS astrodeck_core)
target_include_directories(astrodeck_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(astrodeck_core
  PUBLIC Eigen3::Eigen OpenCV::core OpenCV::imgproc OpenCV::imgcodecs ERFA::erfa
  PRIVATE astrodeck::warnings)
set_target_properties(astrodeck_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The streak fit's per-lane loop (centroid_fit.cpp, pixel_loops.hpp) vectorises only when the
# compiler may evaluate both sides of its selects, which GCC refuses while it must keep
# floating-point traps exact. Nothing here uses traps, and the flag changes no value.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/centroid_fit.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
endif()
