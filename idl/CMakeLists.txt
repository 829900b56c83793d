# astrodeck::idl — C++ types and type support generated from the IDL at build time by
# fastddsgen. Nothing generated is committed: the .idl files are the source.

find_program(FASTDDSGEN_EXECUTABLE fastddsgen)
if(NOT FASTDDSGEN_EXECUTABLE)
  message(FATAL_ERROR
    "fastddsgen not found: install the Debian packages fastddsgen and default-jre-headless "
    "(tools/setup.sh deps), or set FASTDDSGEN_EXECUTABLE to its path")
endif()
# fastddsgen is a Java program; without a runtime it would fail only at build time.
find_program(ASTRODECK_JAVA_EXECUTABLE java HINTS ENV JAVA_HOME PATH_SUFFIXES bin)
if(NOT ASTRODECK_JAVA_EXECUTABLE)
  message(FATAL_ERROR
    "fastddsgen needs a Java runtime: install the Debian package default-jre-headless")
endif()

# fastddsgen also writes the code of every included file (common.idl), so one command
# generates all files: separate commands would write the same outputs concurrently.
set(ASTRODECK_IDL_NAMES common sensor ship service)

set(_idl_out_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
file(MAKE_DIRECTORY "${_idl_out_dir}")  # fastddsgen -d fails on a missing directory

set(_idl_files "")
set(_idl_sources "")
set(_idl_headers "")
foreach(_name IN LISTS ASTRODECK_IDL_NAMES)
  list(APPEND _idl_files "${CMAKE_CURRENT_SOURCE_DIR}/${_name}.idl")
  list(APPEND _idl_sources
    "${_idl_out_dir}/${_name}.cxx"
    "${_idl_out_dir}/${_name}PubSubTypes.cxx")
  list(APPEND _idl_headers
    "${_idl_out_dir}/${_name}.h"
    "${_idl_out_dir}/${_name}PubSubTypes.h")
endforeach()

list(JOIN ASTRODECK_IDL_NAMES ", " _idl_names_text)
add_custom_command(
  OUTPUT ${_idl_sources} ${_idl_headers}
  COMMAND "${FASTDDSGEN_EXECUTABLE}" -replace -d "${_idl_out_dir}"
          -I "${CMAKE_CURRENT_SOURCE_DIR}" ${_idl_files}
  DEPENDS ${_idl_files}
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  COMMENT "fastddsgen: generating astrodeck::msg types from ${_idl_names_text}"
  VERBATIM)

add_library(astrodeck_idl ${_idl_sources} ${_idl_headers})
add_library(astrodeck::idl ALIAS astrodeck_idl)
# SYSTEM: project code compiled with astrodeck::warnings includes these headers; warnings in
# generated code are not ours to fix. The library itself does not link astrodeck::warnings.
target_include_directories(astrodeck_idl SYSTEM PUBLIC
  $<BUILD_INTERFACE:${_idl_out_dir}>)
target_link_libraries(astrodeck_idl PUBLIC fastcdr fastrtps)
set_target_properties(astrodeck_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
