// Files for the tests: a whole file as a string, and a fresh scratch directory.
#pragma once
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace drumsim::test {

// The whole file, byte for byte ("" when it cannot be opened).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// temp_directory_path() / name, emptied and created.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace drumsim::test
