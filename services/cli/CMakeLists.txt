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
  cmd_earth_orientation.cpp
  cmd_solve.cpp
  cmd_fuse.cpp
  cmd_calibrate.cpp
  cmd_calibration.cpp
  cmd_record.cpp
  cmd_replay.cpp
  cmd_report.cpp
  recording_results.cpp
  folder_run.cpp
)
# The git revision at configure time, for the report's inputs ("unknown" outside a git checkout).
execute_process(COMMAND git describe --always --dirty --abbrev=12 WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
  OUTPUT_VARIABLE _astrodeck_git_revision OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _git_result)
if(NOT _git_result EQUAL 0 OR _astrodeck_git_revision STREQUAL "")
  set(_astrodeck_git_revision "unknown")
endif()
target_compile_definitions(astrodeck PRIVATE ASTRODECK_VERSION="${PROJECT_VERSION}"
  ASTRODECK_GIT_REVISION="${_astrodeck_git_revision}")
target_link_libraries(astrodeck PRIVATE astrodeck::app astrodeck::core astrodeck::io astrodeck::dds astrodeck::record astrodeck::report astrodeck_cli_simulate astrodeck::warnings)
