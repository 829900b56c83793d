# astrodeck-sensor: the per-sensor DDS service (thin: DDS in, core pipeline, DDS out).
add_executable(astrodeck-sensor main.cpp sensor_service.cpp)
target_link_libraries(astrodeck-sensor PRIVATE astrodeck::app astrodeck::core astrodeck::io astrodeck::dds astrodeck::warnings)
