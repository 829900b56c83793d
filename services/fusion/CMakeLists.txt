# astrodeck-fusion: the fusion service (thin: DDS in, core fusion engine, DDS out).
add_executable(astrodeck-fusion main.cpp fusion_service.cpp)
target_link_libraries(astrodeck-fusion PRIVATE astrodeck::app astrodeck::core astrodeck::io astrodeck::dds astrodeck::warnings)
