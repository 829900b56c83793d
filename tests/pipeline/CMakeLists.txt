# Core algorithms on the real data: identification against the bundled catalog and the
# per-frame pipeline on simulated frames of the bundled scenarios. They need astrodeck::io to
# load data/ and config/, so they are kept out of the core-only math tests.
astrodeck_add_gtest(astrodeck_identification_tests
  SOURCES test_identification.cpp test_pipeline.cpp
  LIBS astrodeck::core astrodeck::io
  LABELS pipeline)
