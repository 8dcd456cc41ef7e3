add_subdirectory(pipeline)
add_subdirectory(hub)
add_subdirectory(daemon)
add_subdirectory(cli)
