// libFuzzer target: the initial-state and trajectory CSV readers (first byte chooses which).
// Any input must be read or refused with InputError.
#include <cstdint>
#include <sstream>
#include <string>

#include "core/error.h"
#include "io/tablet_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  try {
    if (data[0] & 1) {
      drumsim::read_initial_csv(in, "fuzz.csv");
    } else {
      drumsim::read_trajectory_csv(in, "fuzz.csv", [](const drumsim::Frame&) {});
    }
  } catch (const drumsim::InputError&) {
  }
  return 0;
}
