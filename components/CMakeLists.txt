# One add_subdirectory() per component folder.
add_subdirectory(demo)
