add_subdirectory(common)
add_subdirectory(io)
add_subdirectory(cli)
add_subdirectory(sensor)
