# astrodeck-sensor: the per-sensor DDS service (thin: DDS in, core pipeline, DDS out).
add_executable(astrodeck-sensor main.cpp sensor_service.cpp)
target_compile_definitions(astrodeck-sensor PRIVATE
  ASTRODECK_DEFAULT_CATALOG="${PROJECT_SOURCE_DIR}/data/hipparcos_nav_v75.csv")
target_link_libraries(astrodeck-sensor PRIVATE astrodeck::core astrodeck::io astrodeck::dds astrodeck::warnings)
