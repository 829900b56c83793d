astrodeck_add_gtest(astrodeck_io_tests
  SOURCES test_config_loader.cpp
  LIBS astrodeck::io
  LABELS io)
