add_library(drumsim_core model.cpp overlap_scan.cpp timestep.cpp)
target_include_directories(drumsim_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
