# libFuzzer targets (clang only): cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DDRUMSIM_FUZZ=ON
foreach(target scene csv dump)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE drumsim_io)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
