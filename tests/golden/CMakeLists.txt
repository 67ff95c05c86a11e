# The whole default job: ~17 s, 170 s under ASan + UBSan on a loaded machine (2026-12-17).
drumsim_test(golden_tests SOURCES golden_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 900)
add_dependencies(golden_tests drumsim)
