add_executable(astrodeck
  main.cpp
  args.cpp
  cmd_config.cpp
  cmd_geometry.cpp
)
target_compile_definitions(astrodeck PRIVATE ASTRODECK_VERSION="${PROJECT_VERSION}")
target_link_libraries(astrodeck PRIVATE astrodeck::core astrodeck::io astrodeck::warnings)
