astrodeck_add_gtest(astrodeck_cli_tests
  SOURCES test_cli.cpp
  LABELS cli)
target_compile_definitions(astrodeck_cli_tests PRIVATE ASTRODECK_EXE="$<TARGET_FILE:astrodeck>")
add_dependencies(astrodeck_cli_tests astrodeck)
