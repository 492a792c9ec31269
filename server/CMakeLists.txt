# Libraries, innermost first; each depends only on the ones above it.
add_subdirectory(common)
add_subdirectory(physics)
add_subdirectory(mission)
add_subdirectory(solver)
add_subdirectory(sim)
add_subdirectory(transport)
add_subdirectory(session)
add_subdirectory(app)
