# astrodeck::dds — Fast DDS participant, typed writers and readers with XML QoS profiles, the
# topic/profile table with a type-erased registry of every topic, and the conversions between wire (astrodeck::msg) and core types.

get_filename_component(ASTRODECK_QOS_FILE_DEFAULT
  "${CMAKE_CURRENT_SOURCE_DIR}/../../config/qos/astrodeck_qos.xml" ABSOLUTE)
set(ASTRODECK_QOS_FILE_DEFAULT "${ASTRODECK_QOS_FILE_DEFAULT}" CACHE FILEPATH
  "QoS profile file used when ASTRODECK_QOS_FILE is not set")

# DDS Security's documents are checked with OpenSSL before Fast DDS reads them (security_check).
find_package(OpenSSL REQUIRED)
add_library(astrodeck_dds
  src/participant.cpp
  src/convert.cpp
  src/topic_registry.cpp
  src/security_check.cpp
)
add_library(astrodeck::dds ALIAS astrodeck_dds)
target_include_directories(astrodeck_dds PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(astrodeck_dds
  PUBLIC astrodeck::idl astrodeck::core fastrtps
  PRIVATE astrodeck::warnings OpenSSL::Crypto)
target_compile_definitions(astrodeck_dds PRIVATE
  ASTRODECK_DEFAULT_QOS_FILE="${ASTRODECK_QOS_FILE_DEFAULT}")
