# astrodeck::report — the calibration and sea-trial report as one self-contained HTML page
# (report.hpp), and the SVG charts the command line shares with it (svg_plot.hpp). No DDS.
add_library(astrodeck_report src/report.cpp)
add_library(astrodeck::report ALIAS astrodeck_report)
target_include_directories(astrodeck_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(astrodeck_report
  PUBLIC astrodeck::core astrodeck::io OpenCV::imgcodecs OpenCV::imgproc
  PRIVATE astrodeck::warnings)
