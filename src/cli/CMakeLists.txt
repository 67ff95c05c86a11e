add_library(drumsim_job job.cpp observers.cpp)
target_link_libraries(drumsim_job PUBLIC drumsim_sim drumsim_analysis drumsim_version)
if(TARGET drumsim_render)
  target_sources(drumsim_job PRIVATE frame_observer.cpp)
  target_link_libraries(drumsim_job PUBLIC drumsim_render)
  target_compile_definitions(drumsim_job PUBLIC DRUMSIM_HAVE_RENDER)
endif()

# Every subcommand lives in its own cmd_<name>.cpp and is registered in main.cpp.
file(GLOB DRUMSIM_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(drumsim main.cpp ${DRUMSIM_COMMANDS})
target_link_libraries(drumsim PRIVATE drumsim_job CLI11::CLI11)
install(TARGETS drumsim RUNTIME DESTINATION bin)
