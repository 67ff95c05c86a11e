# The LIGGGHTS backend: deck writer, process runner, dump replay. Needs no library of LIGGGHTS;
# the `liggghts` executable is looked up at run time.
add_library(drumsim_liggghts liggghts_backend.cpp deck.cpp stl_mesh.cpp process.cpp)
target_link_libraries(drumsim_liggghts PUBLIC drumsim_core PRIVATE drumsim_io)
