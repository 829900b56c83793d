# Finds the three OpenCV modules astrodeck uses from Debian's per-module -dev packages
# (libopencv-core-dev, libopencv-imgproc-dev, libopencv-imgcodecs-dev). Those packages ship
# no OpenCVConfig.cmake (only the libopencv-dev meta-package does, and it pulls in every
# module), so the imported targets OpenCV::core, OpenCV::imgproc, OpenCV::imgcodecs are
# made here.
find_path(OpenCVModules_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(_ocv_required OpenCVModules_INCLUDE_DIR)
foreach(_module core imgproc imgcodecs)
  find_library(OpenCVModules_${_module}_LIBRARY opencv_${_module})
  list(APPEND _ocv_required OpenCVModules_${_module}_LIBRARY)
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVModules REQUIRED_VARS ${_ocv_required})
if(OpenCVModules_FOUND)
  foreach(_module core imgproc imgcodecs)
    if(NOT TARGET OpenCV::${_module})
      add_library(OpenCV::${_module} UNKNOWN IMPORTED)
      set_target_properties(OpenCV::${_module} PROPERTIES
        IMPORTED_LOCATION "${OpenCVModules_${_module}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${OpenCVModules_INCLUDE_DIR}")
    endif()
  endforeach()
  set_property(TARGET OpenCV::imgproc PROPERTY INTERFACE_LINK_LIBRARIES OpenCV::core)
  set_property(TARGET OpenCV::imgcodecs PROPERTY INTERFACE_LINK_LIBRARIES OpenCV::imgproc OpenCV::core)
endif()
