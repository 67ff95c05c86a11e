add_library(drumsim_job job.cpp observers.cpp)
target_link_libraries(drumsim_job PUBLIC drumsim_sim drumsim_analysis)
if(TARGET drumsim_render)
  target_link_libraries(drumsim_job PUBLIC drumsim_render)
  target_compile_definitions(drumsim_job PRIVATE DRUMSIM_HAVE_RENDER)
endif()

add_executable(drumsim main.cpp cmd_run.cpp)
target_link_libraries(drumsim PRIVATE drumsim_job CLI11::CLI11)
