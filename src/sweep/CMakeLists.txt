# `drumsim sweep` (issue 7): study files, the worker pool over runs, results.csv, plots.
add_library(drumsim_sweep study.cpp sweep_runner.cpp results.cpp plots.cpp)
target_link_libraries(drumsim_sweep PUBLIC drumsim_job PRIVATE tomlplusplus::tomlplusplus Threads::Threads)
target_compile_definitions(drumsim_sweep PRIVATE DRUMSIM_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
