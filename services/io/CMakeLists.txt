# astrodeck::io — files in and out: YAML config parsing (the only place), the catalog file,
# frame folders, atomic writes. No DDS here.
add_library(astrodeck_io
  src/loaded.cpp
  src/yaml_reader.cpp
  src/config_loader.cpp
  src/catalog_file.cpp
  src/atomic_file.cpp
  src/frame_folder.cpp
  src/frame_prefetch.cpp
  src/identification_cache.cpp
  src/calibration_file.cpp
  src/earth_orientation_file.cpp
  src/sensor_resources.cpp
  src/rate_file.cpp
  src/result_files.cpp
)
add_library(astrodeck::io ALIAS astrodeck_io)
target_include_directories(astrodeck_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(Threads REQUIRED)
target_link_libraries(astrodeck_io
  PUBLIC astrodeck::core
  PRIVATE yaml-cpp Threads::Threads astrodeck::warnings)

# astrodeck::sim_truth — the simulator's truth file. A separate target with its own include
# folder so that estimation code cannot read truth by accident: only code that links this
# target can even include truth_file.hpp. Linked by the simulate command (its own library in
# services/cli), tests and benchmarks.
add_library(astrodeck_sim_truth src/truth_file.cpp)
add_library(astrodeck::sim_truth ALIAS astrodeck_sim_truth)
target_include_directories(astrodeck_sim_truth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/truth/include>)
target_link_libraries(astrodeck_sim_truth
  PUBLIC astrodeck::io
  PRIVATE yaml-cpp astrodeck::warnings)
