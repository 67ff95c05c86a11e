add_executable(drumsim_bench bench_dem.cpp)
target_link_libraries(drumsim_bench PRIVATE drumsim_sim)
target_compile_definitions(drumsim_bench PRIVATE DRUMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TARGET drumsim_bullet)
  add_executable(bench_bullet bench_bullet.cpp)
  target_link_libraries(bench_bullet PRIVATE drumsim_sim)
  target_compile_definitions(bench_bullet PRIVATE DRUMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
