astrodeck_add_gtest(astrodeck_cli_tests
  SOURCES test_cli.cpp test_simulate_cli.cpp
  LIBS astrodeck::io astrodeck::sim_truth
  LABELS cli)
target_compile_definitions(astrodeck_cli_tests PRIVATE ASTRODECK_EXE="$<TARGET_FILE:astrodeck>")
add_dependencies(astrodeck_cli_tests astrodeck)
