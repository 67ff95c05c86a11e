drumsim_test(cli_tests SOURCES test_cli.cpp test_checkpoint.cpp LIBS drumsim_io nlohmann_json::nlohmann_json)
add_dependencies(cli_tests drumsim)
