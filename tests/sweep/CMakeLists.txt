drumsim_test(sweep_tests SOURCES test_study.cpp test_sweep_cli.cpp
             LIBS drumsim_sweep nlohmann_json::nlohmann_json)
add_dependencies(sweep_tests drumsim)
