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
  LIBS astrodeck::core
  LABELS core)
