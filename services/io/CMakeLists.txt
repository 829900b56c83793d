# astrodeck::io — files in and out: YAML config parsing (the only place), later frame
# folders and calibration files. No DDS here.
add_library(astrodeck_io
  src/yaml_reader.cpp
  src/config_loader.cpp
)
add_library(astrodeck::io ALIAS astrodeck_io)
target_include_directories(astrodeck_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(astrodeck_io
  PUBLIC astrodeck::core
  PRIVATE yaml-cpp astrodeck::warnings)
