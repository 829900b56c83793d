# astrodeck::app: what every executable shares (arguments, exit codes, default paths, stop
# signals). No DDS, no YAML.
add_library(astrodeck_app STATIC src/args.cpp src/program.cpp)
add_library(astrodeck::app ALIAS astrodeck_app)
target_include_directories(astrodeck_app PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_definitions(astrodeck_app PRIVATE
  ASTRODECK_DEFAULT_CATALOG="${PROJECT_SOURCE_DIR}/data/hipparcos_nav_v75.csv")
target_link_libraries(astrodeck_app PRIVATE astrodeck::warnings)
