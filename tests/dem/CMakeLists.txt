drumsim_test(dem_tests
  SOURCES test_contact.cpp test_motion.cpp test_neighbor_list.cpp
  LIBS drumsim_backends)
drumsim_test(drum_tests
  SOURCES test_drum.cpp test_determinism.cpp test_contact_history.cpp
  LIBS drumsim_sim)
