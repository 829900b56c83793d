# astrodeck::record — the system's DDS topics recorded into MCAP and replayed from it
# (astrodeck record / replay): type-erased endpoints (astrodeck::dds), our MCAP module, and
# the IDL texts for the omgidl schemas.
add_library(astrodeck_record src/recording.cpp)
add_library(astrodeck::record ALIAS astrodeck_record)
target_include_directories(astrodeck_record PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(astrodeck_record
  PUBLIC astrodeck::dds astrodeck::mcap
  PRIVATE astrodeck::idl_schemas astrodeck::warnings)
