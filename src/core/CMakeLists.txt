add_library(drumsim_core model.cpp overlap_scan.cpp timestep.cpp)
target_include_directories(drumsim_core PUBLIC ${PROJECT_SOURCE_DIR}/src)

# drumsim::version(): regenerated at every build from the project version and git commit.
set(DRUMSIM_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version.cpp)
add_custom_target(drumsim_version_source
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${DRUMSIM_VERSION_CPP}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${DRUMSIM_VERSION_CPP}
  COMMENT "" VERBATIM)
add_library(drumsim_version STATIC ${DRUMSIM_VERSION_CPP})
add_dependencies(drumsim_version drumsim_version_source)
target_include_directories(drumsim_version PUBLIC ${PROJECT_SOURCE_DIR}/src)
