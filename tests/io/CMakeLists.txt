drumsim_test(io_tests SOURCES test_scene.cpp test_csv.cpp test_lammps_dump.cpp LIBS drumsim_io tomlplusplus::tomlplusplus)
