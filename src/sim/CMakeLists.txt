add_library(drumsim_sim fill.cpp prepare.cpp runner.cpp)
target_link_libraries(drumsim_sim PUBLIC drumsim_backends drumsim_io nlohmann_json::nlohmann_json)
