astrodeck_add_gtest(astrodeck_cli_tests
  SOURCES test_cli.cpp test_simulate_cli.cpp
  LIBS astrodeck::io astrodeck::sim_truth
  LABELS cli)
target_compile_definitions(astrodeck_cli_tests PRIVATE ASTRODECK_EXE="$<TARGET_FILE:astrodeck>")
add_dependencies(astrodeck_cli_tests astrodeck)

# End-to-end pipeline tests share simulated folders made once by a ctest fixture.
set(ASTRODECK_SOLVE_DATA ${CMAKE_BINARY_DIR}/test-data/solve)
add_test(NAME solve_data_setup
  COMMAND ${CMAKE_COMMAND} -DASTRODECK=$<TARGET_FILE:astrodeck> -DOUT=${ASTRODECK_SOLVE_DATA}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/make_solve_data.cmake
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(solve_data_setup PROPERTIES FIXTURES_SETUP solve_data LABELS cli TIMEOUT 300)

astrodeck_add_gtest(astrodeck_solve_tests
  SOURCES test_solve_cli.cpp test_calibrate_cli.cpp test_fuse_cli.cpp test_report_cli.cpp
  LIBS astrodeck::io astrodeck::sim_truth
  LABELS cli
  FIXTURES solve_data)
# The report test keeps its headless-Chromium screenshot here.
target_compile_definitions(astrodeck_solve_tests PRIVATE ASTRODECK_EXE="$<TARGET_FILE:astrodeck>"
  ASTRODECK_SOLVE_DATA="${ASTRODECK_SOLVE_DATA}" ASTRODECK_TEST_ARTIFACTS="${CMAKE_BINARY_DIR}/test-artifacts")
add_dependencies(astrodeck_solve_tests astrodeck)
