if(TARGET drumsim_bullet)
  drumsim_test(compare_tests SOURCES compare_test.cpp LIBS nlohmann_json::nlohmann_json)
endif()
