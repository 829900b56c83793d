# astrodeck-make-catalog: regenerates data/hipparcos_nav_v75.csv from Debian's
# stellarium-data files, with the epoch check against Debian's kstars-data files
# (docs/catalog.md). Only running it needs the packages, not building.
add_library(astrodeck_catalog_sources STATIC
  stellarium_stars.cpp kstars_stars.cpp epoch_check.cpp merge_components.cpp)
target_include_directories(astrodeck_catalog_sources PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(astrodeck_catalog_sources
  PUBLIC astrodeck::core ERFA::erfa PRIVATE astrodeck::warnings)

add_executable(astrodeck_make_catalog make_catalog.cpp)
set_target_properties(astrodeck_make_catalog PROPERTIES OUTPUT_NAME astrodeck-make-catalog)
target_link_libraries(astrodeck_make_catalog
  PRIVATE astrodeck_catalog_sources astrodeck::core astrodeck::io astrodeck::warnings)

# Unit tests of the readers and of the epoch check on synthetic data (no packages needed).
if(ASTRODECK_BUILD_TESTS AND COMMAND astrodeck_add_gtest)
  astrodeck_add_gtest(astrodeck_catalog_tool_tests
    SOURCES test_catalog_tool.cpp
    LIBS astrodeck_catalog_sources
    LABELS catalog)
endif()

# Load time of the committed catalog (run from the repository root).
if(ASTRODECK_BUILD_BENCHMARKS AND TARGET benchmark::benchmark_main)
  add_executable(astrodeck_bench_catalog bench_catalog.cpp)
  target_link_libraries(astrodeck_bench_catalog
    PRIVATE astrodeck::core astrodeck::io benchmark::benchmark_main astrodeck::warnings)
endif()
