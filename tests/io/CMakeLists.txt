drumsim_test(io_tests SOURCES test_scene.cpp test_csv.cpp LIBS drumsim_io)
