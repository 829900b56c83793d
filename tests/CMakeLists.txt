include(GoogleTest)
add_subdirectory(support)  # first: defines astrodeck_add_gtest and astrodeck::testing
add_subdirectory(core)
add_subdirectory(pipeline)
add_subdirectory(io)
add_subdirectory(dds)
add_subdirectory(cli)
add_subdirectory(fuzz)
add_subdirectory(deploy)
