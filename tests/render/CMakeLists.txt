drumsim_test(render_tests SOURCES test_pixels.cpp test_parts.cpp LIBS drumsim_render)
drumsim_test(render_cli_tests SOURCES test_render_cli.cpp LIBS drumsim_render drumsim_io)
add_dependencies(render_cli_tests drumsim)
