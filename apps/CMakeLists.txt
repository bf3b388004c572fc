add_subdirectory(samara)
