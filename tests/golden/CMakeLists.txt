drumsim_test(golden_tests SOURCES golden_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(golden_tests drumsim)
