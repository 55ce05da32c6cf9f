# One add_subdirectory() per component folder.
add_subdirectory(demo)
add_subdirectory(recorder)
add_subdirectory(sim)
add_subdirectory(control)
add_subdirectory(eval)
add_subdirectory(route)
add_subdirectory(perception)
add_subdirectory(imagination)
