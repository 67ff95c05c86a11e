# Coating statistics (issue 3). Backend-neutral: reads frames, never a backend.
add_library(drumsim_analysis drum_geometry.cpp visible_area.cpp surface_ratio.cpp
            free_surface.cpp events.cpp coating_analysis.cpp analysis_output.cpp)
target_link_libraries(drumsim_analysis PUBLIC drumsim_core drumsim_io nlohmann_json::nlohmann_json)
