// The settled bed's tangential springs carried into the next backend (contact_history, then
// set_contact_history after init): prepare() hands them from the settling to the rotation run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "backends/backend.h"
#include "core/error.h"
#include "io/scene_io.h"
#include "sim/prepare.h"

namespace drumsim {
namespace {

double max_distance(const State& a, const State& b) {
  double d = 0;
  for (int i = 0; i < a.n; ++i) d = std::max(d, norm(a.position(i) - b.position(i)));
  return d;
}

// A settled bed (drum at rest, 300 tablets) handed to a new backend after 500 steps continues
// as the first backend does over the next 500: the only difference is the first half kick's
// forces, evaluated afresh from the state (the dashpots see the step's end velocities, not its
// middle ones), which moves no tablet by more than 1e-9 m (5e-7 radii; measured 1.2e-11 m).
// Without the springs every contact starts unloaded and the bed slumps (measured 22 um); more
// than 1e-6 m is required. At 2 threads the hand-over gives the 1-thread state bit for bit.
TEST(ContactHistory, ASettledBedHandedOverContinuesAsIfUninterrupted) {
  const Scene scene = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                                 {"tablets.count=300", "simulation.settle=0.3"});
  const Prepared p = prepare(scene);
  ASSERT_GT(p.contacts.pairs.size(), 300u);
  Model still = p.model;
  still.omega = 0;
  auto first = make_backend("dem", BackendOptions{});
  State s = p.state;
  first->init(still, s);
  first->set_contact_history(p.contacts);
  first->step(still, s, 500);
  const ContactHistory h = first->contact_history();
  const State handed = s;
  first->step(still, s, 500);
  auto continued = [&](bool carry, int threads) {
    BackendOptions o;
    o.threads = threads;
    auto next = make_backend("dem", o);
    State t = handed;
    next->init(still, t);
    if (carry) next->set_contact_history(h);
    next->step(still, t, 500);
    return t;
  };
  const State carried = continued(true, 1);
  EXPECT_LT(max_distance(s, carried), 1e-9);
  EXPECT_GT(max_distance(s, continued(false, 1)), 1e-6);
  EXPECT_EQ(state_hash(continued(true, 2)), state_hash(carried));
}

// What a backend is given is what it reports, in the caller's numbering although the backend
// renumbers the tablets in cell order. Given the settled springs, a backend truncates those at
// the Coulomb limit to its own (the velocities were zeroed after settling, so the dashpots no
// longer add to F_n); given what it then reports, a second backend reports the same, to 1e-12
// of the largest spring (they are projected once more onto their tangent planes). A history
// that does not fit the scene's counts (walls, or a pair outside its tablets or not in
// increasing order) is refused; one of another scene with the same counts is not detected (its
// pairs that this bed does not list are dropped).
TEST(ContactHistory, RoundTripsAndRefusesAHistoryThatDoesNotFit) {
  const Scene scene = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml",
                                 {"tablets.count=300", "simulation.settle=0.3"});
  const Prepared p = prepare(scene);
  auto handed = [&](const ContactHistory& h) {
    auto dem = make_backend("dem", BackendOptions{});
    dem->init(p.model, p.state);
    dem->set_contact_history(h);
    return dem->contact_history();
  };
  const ContactHistory once = handed(p.contacts), back = handed(once);
  ASSERT_EQ(back.pairs.size(), once.pairs.size());
  ASSERT_EQ(back.wall_springs.size(), once.wall_springs.size());
  double largest = 0;
  for (const auto& q : once.pairs)
    for (double c : q.spring) largest = std::max(largest, std::abs(c));
  ASSERT_GT(largest, 0.0);
  for (std::size_t k = 0; k < back.pairs.size(); ++k) {
    const auto &a = once.pairs[k], &b = back.pairs[k];
    ASSERT_EQ(a.i, b.i);
    ASSERT_EQ(a.j, b.j);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.spring[c], b.spring[c], 1e-12 * largest);
  }
  for (std::size_t k = 0; k < back.wall_springs.size(); ++k)
    EXPECT_NEAR(back.wall_springs[k], once.wall_springs[k], 1e-12 * largest);

  auto dem = make_backend("dem", BackendOptions{});
  dem->init(p.model, p.state);
  ContactHistory wrong = p.contacts;
  wrong.walls += 1;
  EXPECT_THROW(dem->set_contact_history(wrong), InputError);
  wrong = p.contacts;
  wrong.pairs.push_back({5, 5, {}});
  EXPECT_THROW(dem->set_contact_history(wrong), InputError);
  wrong.pairs.back() = {0, p.model.n, {}};
  EXPECT_THROW(dem->set_contact_history(wrong), InputError);
}

}  // namespace
}  // namespace drumsim
