# Libraries, in dependency order (DESIGN §2): dependencies point one way.
add_subdirectory(core)
add_subdirectory(cli)
add_subdirectory(fuzzy)
add_subdirectory(coord)
add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(session)
add_subdirectory(plot)
