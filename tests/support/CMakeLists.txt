add_library(astrodeck_testing INTERFACE)
add_library(astrodeck::testing ALIAS astrodeck_testing)
target_include_directories(astrodeck_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(astrodeck_testing INTERFACE astrodeck::core GTest::gmock GTest::gtest)

# astrodeck_add_gtest(name SOURCES... LIBS... [LABELS...] [FIXTURES...] [RESOURCE_LOCK...]):
# one test executable, each TEST registered with ctest on its own so failures are named.
# FIXTURES are ctest fixtures (FIXTURES_REQUIRED) every test of it needs; RESOURCE_LOCK
# names what its tests must not share with another test at the same time (ctest -j).
function(astrodeck_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS;FIXTURES;RESOURCE_LOCK" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} astrodeck::testing GTest::gmock_main
                                        astrodeck::warnings)
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 120 FIXTURES_REQUIRED "${ARG_FIXTURES}"
               RESOURCE_LOCK "${ARG_RESOURCE_LOCK}"
    DISCOVERY_TIMEOUT 60)
endfunction()
