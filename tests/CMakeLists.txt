include(GoogleTest)
# TEMP while the DDS layer is being written
foreach(dir support core io dds cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
