drumsim_test(core_tests SOURCES test_page_vector.cpp test_material_laws.cpp LIBS drumsim_core)
