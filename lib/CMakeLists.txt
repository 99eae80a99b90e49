# Libraries, in dependency order (DESIGN §2): dependencies point one way.
add_subdirectory(core)
add_subdirectory(cli)
add_subdirectory(control)
