# astrodeck::mcap — our MCAP writer and reader (the mcap.dev specification): records,
# chunks with zstd and CRC-32, the summary. Bytes only: no DDS, no core types.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)

add_library(astrodeck_mcap
  src/writer.cpp
  src/reader.cpp
)
add_library(astrodeck::mcap ALIAS astrodeck_mcap)
target_include_directories(astrodeck_mcap PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(astrodeck_mcap
  PRIVATE PkgConfig::ZSTD ZLIB::ZLIB astrodeck::warnings)
