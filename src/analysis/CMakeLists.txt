# Coating statistics (issue 3). Backend-neutral: reads frames, never a backend.
add_library(drumsim_analysis INTERFACE)
target_link_libraries(drumsim_analysis INTERFACE drumsim_core)
