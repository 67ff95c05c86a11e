if(TARGET drumsim_bullet)
  drumsim_test(bullet_tests SOURCES bounce_test.cpp drum_test.cpp LIBS drumsim_sim)
endif()
