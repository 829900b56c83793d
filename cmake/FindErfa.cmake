# ERFA (Debian liberfa-dev) ships neither a CMake config nor, on every release, a .pc file.
find_path(ERFA_INCLUDE_DIR erfa.h)
find_library(ERFA_LIBRARY erfa)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Erfa REQUIRED_VARS ERFA_LIBRARY ERFA_INCLUDE_DIR)
if(Erfa_FOUND AND NOT TARGET ERFA::erfa)
  add_library(ERFA::erfa UNKNOWN IMPORTED)
  set_target_properties(ERFA::erfa PROPERTIES
    IMPORTED_LOCATION "${ERFA_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${ERFA_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES m)
endif()
