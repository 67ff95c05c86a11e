// Determinism: the same scene and seed give bit-identical states run to run and at 1 and 2
// threads (the force gather order does not depend on the thread count: docs/dem.md).
#include <gtest/gtest.h>

#include "backends/backend.h"
#include "io/scene_io.h"
#include "sim/prepare.h"

namespace drumsim {
namespace {

std::uint64_t run_hash(const Prepared& p, int threads, int steps) {
  BackendOptions o;
  o.threads = threads;
  auto dem = make_backend("dem", o);
  State s = p.state;
  dem->init(p.model, s);
  dem->step(p.model, s, steps);
  return state_hash(s);
}

TEST(Determinism, SameSeedSameStateAtOneAndTwoThreads) {
  const Scene scene =
      load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                 {"tablets.count=300", "simulation.settle=0.2", "drum.rpm=150"});
  const Prepared a = prepare(scene), b = prepare(scene);
  ASSERT_EQ(state_hash(a.state), state_hash(b.state)) << "settling is not reproducible";
  const int steps = 3000;
  const std::uint64_t h1 = run_hash(a, 1, steps);
  EXPECT_EQ(h1, run_hash(a, 1, steps));
  EXPECT_EQ(h1, run_hash(a, 2, steps));
  // A different seed gives a different packing.
  const Scene other = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                                 {"tablets.count=300", "simulation.settle=0.2", "simulation.seed=2"});
  EXPECT_NE(state_hash(prepare(other).state), state_hash(a.state));
}

}  // namespace
}  // namespace drumsim
