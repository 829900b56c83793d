# Math tests: core and GoogleTest only.
astrodeck_add_gtest(astrodeck_core_tests
  SOURCES test_frames.cpp test_camera.cpp test_config_validate.cpp test_time.cpp test_refraction.cpp
          test_apparent_place.cpp
          test_catalog.cpp
          test_render.cpp
          test_extraction.cpp
          test_simulator.cpp
          test_attitude.cpp
          test_calibration.cpp
  LIBS astrodeck::core
  LABELS core)

# Identification against the real catalog: needs astrodeck::io to load data/, so it is kept
# out of the core-only astrodeck_core_tests.
astrodeck_add_gtest(astrodeck_identification_tests
  SOURCES test_identification.cpp test_pipeline.cpp
  LIBS astrodeck::core astrodeck::io
  LABELS core)
