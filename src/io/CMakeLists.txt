add_library(drumsim_io scene_schema.cpp scene_io.cpp atomic_file.cpp tablet_csv.cpp checkpoint.cpp
            lammps_dump.cpp)
target_link_libraries(drumsim_io PUBLIC drumsim_core PRIVATE tomlplusplus::tomlplusplus)
