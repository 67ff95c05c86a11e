# Off-screen rendering (issue 5): OSMesa (llvmpipe) GL 4.5 core context, drum / bed / spray-zone
# drawing, CPU overlays (colour bar, labels) and a libpng writer. Depends on core only.
add_library(drumsim_render
  camera.cpp color_map.cpp gl_context.cpp image.cpp meshes.cpp overlay.cpp png_writer.cpp
  render_input.cpp renderer.cpp shaders.cpp text.cpp video.cpp)
target_link_libraries(drumsim_render PUBLIC drumsim_core PRIVATE PkgConfig::OSMESA PNG::PNG)
# libOSMesa exports the whole GL API itself (no libGL, no loader).
target_compile_definitions(drumsim_render PRIVATE GL_GLEXT_PROTOTYPES)
