# `astrodeck simulate` writes the simulator's truth files, so it is the one command built
# against astrodeck::sim_truth; the other commands (solve, calibrate, ...) cannot include
# truth_file.hpp (its include folder is not theirs).
add_library(astrodeck_cli_simulate STATIC cmd_simulate.cpp)
target_link_libraries(astrodeck_cli_simulate PRIVATE astrodeck::app astrodeck::core astrodeck::io astrodeck::dds
  astrodeck::sim_truth astrodeck::warnings)

add_executable(astrodeck
  main.cpp
  cmd_config.cpp
  cmd_geometry.cpp
  cmd_observe.cpp
  cmd_topics.cpp
  cmd_solve.cpp
  cmd_fuse.cpp
  cmd_calibrate.cpp
  cmd_calibration.cpp
  cmd_record.cpp
  cmd_replay.cpp
  folder_run.cpp
)
target_compile_definitions(astrodeck PRIVATE ASTRODECK_VERSION="${PROJECT_VERSION}")
target_link_libraries(astrodeck PRIVATE astrodeck::app astrodeck::core astrodeck::io astrodeck::dds astrodeck::record astrodeck_cli_simulate astrodeck::warnings)
