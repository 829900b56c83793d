# Math tests: core and GoogleTest only (tests that need io to load the real catalog and
# configs are in tests/pipeline).
astrodeck_add_gtest(astrodeck_core_tests
  SOURCES test_frames.cpp test_camera.cpp test_config_validate.cpp test_time.cpp test_refraction.cpp
          test_apparent_place.cpp
          test_catalog.cpp
          test_render.cpp
          test_extraction.cpp
          test_simulator.cpp
          test_attitude.cpp
          test_calibration.cpp
          test_dock_calibration.cpp
          test_fusion.cpp
          test_components.cpp
          test_pixel_loops.cpp
          test_cramer_rao.cpp
          test_earth_orientation.cpp
  LIBS astrodeck::core
  LABELS core)
# The run-based component labeller is internal to core (core/src/components.hpp).
target_include_directories(astrodeck_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
