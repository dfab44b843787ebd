add_subdirectory(photometric)
add_subdirectory(deformation)
add_subdirectory(mapping)
