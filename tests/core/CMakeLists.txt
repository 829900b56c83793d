# Math tests: core and GoogleTest only.
astrodeck_add_gtest(astrodeck_core_tests
  SOURCES test_frames.cpp test_camera.cpp test_config_validate.cpp
  LIBS astrodeck::core
  LABELS core)
