astrodeck_add_gtest(astrodeck_io_tests
  SOURCES test_atomic_file.cpp
          test_config_loader.cpp
          test_catalog_file.cpp
          test_frame_folder.cpp
          test_frame_prefetch.cpp
          test_pipeline_files.cpp
          test_rate_file.cpp
          test_earth_orientation_file.cpp
          test_result_files.cpp
          test_report.cpp
  LIBS astrodeck::io astrodeck::report
  LABELS io)

astrodeck_add_gtest(astrodeck_mcap_tests
  SOURCES test_mcap.cpp
  LIBS astrodeck::mcap
  LABELS io)
