# One add_subdirectory() per component folder.
