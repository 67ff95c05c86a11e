// libFuzzer target: the LAMMPS/LIGGGHTS `dump custom` reader (io/lammps_dump.h).
// Any input must be read or refused with InputError. A frame that is read must keep the
// reader's promises: arrays of matching lengths, ids strictly increasing, finite values,
// radii > 0.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/lammps_dump.h"

namespace {

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

void check_frame(const drumsim::Frame& f) {
  const std::size_t n = f.id.size();
  const bool lengths = f.pos.size() == 3 * n && f.radius.size() == n &&
                       (f.vel.empty() || f.vel.size() == 3 * n) &&
                       (f.omega.empty() || f.omega.size() == 3 * n);
  if (!lengths) std::abort();
  for (std::size_t k = 1; k < n; ++k)
    if (!(f.id[k - 1] < f.id[k])) std::abort();
  if (!all_finite(f.pos) || !all_finite(f.vel) || !all_finite(f.omega)) std::abort();
  for (double r : f.radius)
    if (!(r > 0) || !std::isfinite(r)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    drumsim::read_lammps_dump(in, "fuzz.dump", check_frame);
  } catch (const drumsim::InputError&) {
  }
  return 0;
}
