# LIGGGHTS backend: deck and dump tests always; running tests skip without a liggghts binary.
drumsim_test(liggghts_tests
  SOURCES deck_test.cpp run_test.cpp repose_test.cpp analyze_test.cpp
  LIBS drumsim_sim drumsim_liggghts drumsim_analysis nlohmann_json::nlohmann_json)
