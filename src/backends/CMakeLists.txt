add_library(drumsim_dem dem/dem_backend.cpp dem/neighbor_list.cpp)
target_link_libraries(drumsim_dem PUBLIC drumsim_core PRIVATE OpenMP::OpenMP_CXX)
# The contact kernel computes both outcomes of the Coulomb test and selects one; GCC vectorises
# that only when it may assume floating-point operations do not trap (we never enable FP traps;
# values are unchanged).
target_compile_options(drumsim_dem PRIVATE -fno-trapping-math)

if(DRUMSIM_BULLET AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bullet/CMakeLists.txt)
  add_subdirectory(bullet)
endif()

add_subdirectory(liggghts)

add_library(drumsim_backends registry.cpp)
target_link_libraries(drumsim_backends PUBLIC drumsim_dem drumsim_liggghts)
if(TARGET drumsim_bullet)
  target_link_libraries(drumsim_backends PUBLIC drumsim_bullet)
  target_compile_definitions(drumsim_backends PRIVATE DRUMSIM_HAVE_BULLET)
endif()
