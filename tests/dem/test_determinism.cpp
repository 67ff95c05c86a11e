// Determinism: the same scene and seed give bit-identical states run to run, at 1, 2 and 3
// threads (each tablet's force is summed in pair order whatever the split between threads:
// docs/dem.md), and whether the steps are taken in one call or several.
#include <gtest/gtest.h>

#include "backends/backend.h"
#include "core/error.h"
#include "io/scene_io.h"
#include "sim/prepare.h"

namespace drumsim {
namespace {

// The state after `steps` steps taken in `calls` equal calls.
std::uint64_t run_hash(const Prepared& p, int threads, int steps, int calls = 1) {
  BackendOptions o;
  o.threads = threads;
  auto dem = make_backend("dem", o);
  State s = p.state;
  dem->init(p.model, s);
  for (int c = 0; c < calls; ++c) dem->step(p.model, s, steps / calls);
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
  // Three threads split the tablets unevenly and put more pairs across the splits.
  EXPECT_EQ(h1, run_hash(a, 3, steps));
  // A call ends with a half kick and keeps the forces; the next starts from them.
  EXPECT_EQ(h1, run_hash(a, 1, steps, 6));
  EXPECT_EQ(h1, run_hash(a, 2, steps, 6));
  // A different seed gives a different packing.
  const Scene other = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                                 {"tablets.count=300", "simulation.settle=0.2", "simulation.seed=2"});
  EXPECT_NE(state_hash(prepare(other).state), state_hash(a.state));
}

// A failure stops every thread at the same step and is reported the same at any thread count:
// with a tiny overlap limit the settled bed trips the guard at once.
TEST(Determinism, FailureIsTheSameAtOneTwoAndThreeThreads) {
  const Scene scene =
      load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                 {"tablets.count=300", "simulation.settle=0.2", "drum.rpm=150"});
  Prepared p = prepare(scene);
  p.model.max_overlap = 1e-4;
  std::string first;
  for (int threads : {1, 2, 3}) {
    BackendOptions o;
    o.threads = threads;
    auto dem = make_backend("dem", o);
    State s = p.state;
    dem->init(p.model, s);
    try {
      dem->step(p.model, s, 100);
      ADD_FAILURE() << "no failure at " << threads << " threads";
    } catch (const RunError& e) {
      if (first.empty()) first = e.what();
      EXPECT_EQ(first, e.what()) << threads << " threads";
      EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
      // (a limit below 0.5 % was printed as "0 %")
      EXPECT_NE(std::string(e.what()).find("(limit contact.max_overlap = 0.01 %)"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace drumsim
