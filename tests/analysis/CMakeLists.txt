# Coating statistics: geometry and counting against analytic answers (fast), then a short drum
# run through the CLI, online vs offline.
drumsim_test(analysis_unit_tests
  SOURCES visible_area_test.cpp surface_ratio_test.cpp events_test.cpp free_surface_test.cpp
          lammps_dump_test.cpp coating_analysis_test.cpp
  LIBS drumsim_analysis drumsim_io)
drumsim_test(analysis_cli_tests SOURCES analysis_cli_test.cpp analysis_checkpoint_test.cpp
  LIBS nlohmann_json::nlohmann_json)
