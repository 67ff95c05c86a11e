drumsim_test(core_tests SOURCES test_page_vector.cpp LIBS drumsim_core)
