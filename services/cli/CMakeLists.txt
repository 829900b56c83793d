add_executable(astrodeck
  main.cpp
  args.cpp
  cmd_config.cpp
  cmd_geometry.cpp
  cmd_observe.cpp
  cmd_topics.cpp
  cmd_simulate.cpp
  cmd_solve.cpp
  cmd_calibrate.cpp
  cmd_calibration.cpp
  folder_run.cpp
)
target_compile_definitions(astrodeck PRIVATE ASTRODECK_VERSION="${PROJECT_VERSION}"
  ASTRODECK_DEFAULT_CATALOG="${PROJECT_SOURCE_DIR}/data/hipparcos_nav_v75.csv")
target_link_libraries(astrodeck PRIVATE astrodeck::core astrodeck::io astrodeck::dds astrodeck::sim_truth astrodeck::warnings)
