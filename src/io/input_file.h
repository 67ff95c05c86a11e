// Opening an input file for reading, with the errors every reader gives: a directory (which
// opens as an empty stream) and a missing or unreadable file, each naming the path.
#pragma once
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace drumsim {

// `what` names the expected content, e.g. "trajectory CSV".
inline std::ifstream open_input(const std::string& path, const char* what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": is a directory; expected the " + std::string(what));
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open " + what + " (missing or unreadable)");
  return in;
}

}  // namespace drumsim
