// The LIGGGHTS deck as text: the physics it states (materials, contact law, dt, gravity, walls),
// the data file (the packing, exactly), the meshes. Needs no LIGGGHTS binary.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "backends/liggghts/deck.h"
#include "backends/liggghts/stl_mesh.h"
#include "core/error.h"
#include "io/scene_io.h"

namespace drumsim::liggghts {
namespace {

// A small scene: 3 tablets at rest at known places, distinct tablet and wall materials.
struct Fixture {
  Scene scene;
  Model model;
  State state;
};

Fixture make_fixture(const std::vector<std::string>& sets = {}) {
  std::vector<std::string> all = {"material.wall.youngs_modulus=2.5e5",
                                  "material.wall.poisson_ratio=0.25",
                                  "material.wall.restitution=0.8", "material.wall.friction=0.4"};
  all.insert(all.end(), sets.begin(), sets.end());
  Fixture f;
  f.scene = load_scene(std::string(DRUMSIM_SOURCE_DIR) + "/scenes/yamane1995.toml", all);
  const std::vector<double> radius = {0.002, 0.0021, 0.0019};
  f.model = compile_model(f.scene, radius, 8.5e-5);
  TabletSet t;
  t.id = {0, 1, 7};
  t.radius = radius;
  t.pos = {0.001, -0.026, 0.0, -0.01, -0.025, 0.01, 0.012, -0.024, -0.02};
  t.vel = {0.1, 0, 0, 0, -0.2, 0, 0, 0, 0.05};
  t.omega = {0, 0, 1, 0, 0, 0, 3, 0, 0};
  f.state = make_state(t);
  return f;
}

std::string file_of(const std::vector<DeckFile>& files, const std::string& path) {
  for (const DeckFile& f : files)
    if (f.path == path) return f.contents;
  ADD_FAILURE() << "no file " << path;
  return "";
}

// The numbers after `key` on the first line that contains it.
std::vector<double> numbers_after(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no '" << key << "' in the deck";
    return {};
  }
  std::istringstream line(text.substr(at + key.size(), text.find('\n', at) - at - key.size()));
  std::vector<double> v;
  for (double x; line >> x;) v.push_back(x);
  return v;
}

DeckSpec spec(std::int64_t steps = 1000, std::int64_t every = 20) {
  DeckSpec s;
  s.title = "test";
  s.total_steps = steps;
  s.dump_every = every;
  return s;
}

TEST(LiggghtsDeck, StatesTheContactLawMaterialsAndStep) {
  const Fixture f = make_fixture();
  const auto files = build_deck(f.model, f.state, spec());
  const std::string in = file_of(files, kDeckFile);
  EXPECT_NE(in.find("pair_style      gran model hertz tangential history limitForce on"),
            std::string::npos);
  EXPECT_NE(in.find("soft_particles  yes"), std::string::npos);
  EXPECT_NE(in.find("fix integrate all nve/sphere"), std::string::npos);
  // E and nu per type, recovered from the model's E*, G* to round-off.
  const auto e = numbers_after(in, "youngsModulus peratomtype");
  const auto nu = numbers_after(in, "poissonsRatio peratomtype");
  ASSERT_EQ(e.size(), 2u);
  ASSERT_EQ(nu.size(), 2u);
  EXPECT_NEAR(e[0], 1.0e5, 1e-6);
  EXPECT_NEAR(nu[0], 0.3, 1e-12);
  EXPECT_NEAR(e[1], 2.5e5, 1e-6);
  EXPECT_NEAR(nu[1], 0.25, 1e-12);
  // e and mu per type pair: tablet-tablet from the tablet material, the rest from the wall's;
  // e such that LIGGGHTS' sqrt(5) |ln e| / sqrt(ln^2 e + pi^2) is the model's alpha*.
  const auto e_pair = numbers_after(in, "coefficientRestitution peratomtypepair");
  ASSERT_EQ(e_pair.size(), 5u);
  auto closed_form = [](double e) {
    return std::sqrt(5.0) * -std::log(e) / std::hypot(std::log(e), std::numbers::pi);
  };
  EXPECT_NEAR(closed_form(e_pair[1]), f.model.tablet_tablet.alpha_star, 1e-12);
  EXPECT_NEAR(closed_form(e_pair[2]), f.model.tablet_wall.alpha_star, 1e-12);
  EXPECT_EQ(e_pair[2], e_pair[3]);
  EXPECT_EQ(numbers_after(in, "coefficientFriction peratomtypepair"),
            (std::vector<double>{2, 0.3, 0.4, 0.4, 0.4}));
  // Same step, exactly; gravity as magnitude and unit vector.
  EXPECT_EQ(numbers_after(in, "variable dt         equal"), (std::vector<double>{8.5e-5}));
  EXPECT_EQ(numbers_after(in, "fix gravity all gravity"), (std::vector<double>{9.81}));
  EXPECT_NE(in.find("vector 0 -1 0"), std::string::npos);
  EXPECT_EQ(numbers_after(in, "variable nsteps     equal"), (std::vector<double>{1000}));
  EXPECT_EQ(numbers_after(in, "variable dumpevery  equal"), (std::vector<double>{20}));
  // 1000 is a multiple of 20: no extra final dump.
  EXPECT_EQ(in.find("write_dump"), std::string::npos);
}

TEST(LiggghtsDeck, RestitutionIsTheScenesWithClosedFormCalibration) {
  const Fixture f = make_fixture({"contact.damping_calibration=\"closed-form\""});
  const std::string in = file_of(build_deck(f.model, f.state, spec()), kDeckFile);
  const auto e = numbers_after(in, "coefficientRestitution peratomtypepair");
  ASSERT_EQ(e.size(), 5u);
  EXPECT_NEAR(e[1], 0.9, 1e-12);
  EXPECT_NEAR(e[2], 0.8, 1e-12);
  // The exact calibration (default) needs a little more damping than the closed form: the deck
  // passes the e whose closed form is the exact alpha*, inverted analytically,
  // e_L = exp(-alpha* pi / sqrt(5 - alpha*^2)), which lies below the scene's 0.9.
  const Fixture g = make_fixture();
  const double a = g.model.tablet_tablet.alpha_star;
  const double e_l = liggghts_restitution(g.model.tablet_tablet);
  EXPECT_NEAR(e_l, std::exp(-a * std::numbers::pi / std::sqrt(5 - a * a)), 1e-12);
  EXPECT_LT(e_l, 0.9 - 1e-3);
}

TEST(LiggghtsDeck, PrimitiveCylinderTurnsSoTheContactPointMovesWithTheDrum) {
  const Fixture f = make_fixture();
  const std::string in = file_of(build_deck(f.model, f.state, spec()), kDeckFile);
  EXPECT_NE(in.find("primitive type 2 zcylinder 0.029999999999999999 0 0 shear x ${wall_omega}"),
            std::string::npos);
  // LIGGGHTS: v_wall = w' z x r_centre; the contact is at R_d: w' = Omega R_d / (R_d - r_mean).
  const double omega = 50.0 * 2 * std::numbers::pi / 60;
  const double r_mean = (0.002 + 0.0021 + 0.0019) / 3;
  const auto w = numbers_after(in, "variable wall_omega equal");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0], omega * 0.03 / (0.03 - r_mean), 1e-12);
  // Rotating end walls: static discs with a surface angular velocity.
  EXPECT_NE(in.find("fix end_lo all mesh/surface file meshes/end_lo.stl type 2 surface_ang_vel "
                    "origin 0 0 0 axis 0 0 1 omega ${omega}"),
            std::string::npos);
  EXPECT_NE(in.find("meshes end_lo end_hi limitForce on"), std::string::npos);
  EXPECT_EQ(in.find("move/mesh"), std::string::npos);
}

TEST(LiggghtsDeck, StationaryAndMissingEndWalls) {
  Fixture f = make_fixture({"drum.end_walls=\"stationary\""});
  std::string in = file_of(build_deck(f.model, f.state, spec()), kDeckFile);
  EXPECT_NE(in.find("primitive type 2 zplane -0.029999999999999999"), std::string::npos);
  EXPECT_NE(in.find("primitive type 2 zplane 0.029999999999999999"), std::string::npos);
  EXPECT_EQ(in.find("mesh/surface"), std::string::npos);
  f = make_fixture({"drum.end_walls=\"none\""});
  in = file_of(build_deck(f.model, f.state, spec()), kDeckFile);
  EXPECT_EQ(in.find("zplane"), std::string::npos);
  EXPECT_EQ(in.find("mesh/surface"), std::string::npos);
  EXPECT_NE(in.find("boundary        m m m"), std::string::npos);
}

TEST(LiggghtsDeck, MeshDrumTurnsWithMoveMesh) {
  const Fixture f = make_fixture();
  DeckSpec s = spec();
  s.walls = LiggghtsWalls::kMesh;
  const auto files = build_deck(f.model, f.state, s);
  const std::string in = file_of(files, kDeckFile);
  const double period = 60.0 / 50.0;
  for (const char* id : {"drum", "end_lo", "end_hi"}) {
    const auto p = numbers_after(in, std::string("move/mesh mesh ") + id +
                                         " rotate origin 0 0 0 axis 0 0 1 period");
    ASSERT_EQ(p.size(), 1u) << id;
    EXPECT_NEAR(p[0], period, 1e-12);
  }
  EXPECT_NE(in.find("meshes drum end_lo end_hi"), std::string::npos);
  EXPECT_FALSE(file_of(files, "meshes/drum.stl").empty());
}

TEST(LiggghtsDeck, DataFileHoldsThePackingExactly) {
  const Fixture f = make_fixture();
  const std::string data = file_of(build_deck(f.model, f.state, spec()), kDataFile);
  EXPECT_NE(data.find("3 atoms\n2 atom types"), std::string::npos);
  std::istringstream in(data.substr(data.find("Atoms\n\n") + 7));
  for (int i = 0; i < 3; ++i) {
    int id = 0, type = 0;
    double d = 0, rho = 0, x = 0, y = 0, z = 0;
    in >> id >> type >> d >> rho >> x >> y >> z;
    EXPECT_EQ(id, f.state.id[i] + kIdOffset);
    EXPECT_EQ(type, kTabletType);
    EXPECT_EQ(d, 2 * f.model.radius[i]);
    EXPECT_NEAR(rho, 2690.0, 1e-9);
    EXPECT_EQ(x, f.state.pos[3 * i]);  // %.17g round-trips doubles exactly
    EXPECT_EQ(y, f.state.pos[3 * i + 1]);
    EXPECT_EQ(z, f.state.pos[3 * i + 2]);
  }
  std::istringstream vin(data.substr(data.find("Velocities\n\n") + 12));
  for (int i = 0; i < 3; ++i) {
    int id = 0;
    double v[6];
    vin >> id >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5];
    EXPECT_EQ(id, f.state.id[i] + kIdOffset);
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(v[d], f.state.vel[3 * i + d]);
      EXPECT_EQ(v[3 + d], f.state.omega[3 * i + d]);
    }
  }
}

TEST(LiggghtsDeck, LastFrameIsWrittenWhenRunLengthIsNotAMultipleOfTheDumpInterval) {
  const Fixture f = make_fixture();
  const std::string in = file_of(build_deck(f.model, f.state, spec(1001, 20)), kDeckFile);
  EXPECT_NE(in.find("write_dump all custom post/dump.0000001001.liggghts"), std::string::npos);
  EXPECT_EQ(dump_path(23), "post/dump.0000000023.liggghts");
}

// Each refusal names the scene key it is about (InputError::key), for the CLI to say where
// that key was given.
TEST(LiggghtsDeck, RefusesWhatLiggghtsCannotExpress) {
  auto key_of_refusal = [](const Fixture& f) {
    try {
      build_deck(f.model, f.state, spec());
    } catch (const InputError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(key_of_refusal(make_fixture({"contact.tangential_damping=\"tsuji\""})),
            "contact.tangential_damping");
  EXPECT_EQ(key_of_refusal(make_fixture({"contact.slip_direction=\"velocity\""})),
            "contact.slip_direction");
  Fixture f = make_fixture();
  f.model.drum_enabled = false;
  EXPECT_EQ(key_of_refusal(f), "drum.enabled");
  EXPECT_EQ(key_of_refusal(make_fixture({"material.tablet.restitution=0.04"})),
            "material.tablet.restitution");
  EXPECT_EQ(key_of_refusal(make_fixture({"material.wall.restitution=0.04"})),
            "material.wall.restitution");
  EXPECT_EQ(key_of_refusal(make_fixture()), "(accepted)");
}

TEST(LiggghtsMesh, CylinderIsAreaEquivalentWithInwardNormalsAndSmallSagitta) {
  const double rd = 0.03, r_min = 0.002;
  const int n = drum_facets(rd, r_min);
  const double a = area_equivalent_apothem(rd, n);
  // Prism area N a^2 tan(pi/N) equals the circle's; the sagitta is within the bound.
  EXPECT_NEAR(n * a * a * std::tan(std::numbers::pi / n), std::numbers::pi * rd * rd, 1e-15);
  EXPECT_LE(a / std::cos(std::numbers::pi / n) - a, kMaxSagittaFraction * r_min);
  const auto tris = cylinder_mesh(a, 0.03, n, 3);
  EXPECT_EQ(tris.size(), static_cast<std::size_t>(2 * n * 3));
  for (const Triangle& t : tris) {
    const Vec3 c = (t.a + t.b + t.c) / 3.0;
    const Vec3 radial = normalized(Vec3{c.x, c.y, 0});
    EXPECT_LT(dot(t.normal(), radial), -0.999);  // towards the axis
    EXPECT_NEAR(std::hypot(t.a.x, t.a.y), a / std::cos(std::numbers::pi / n), 1e-15);
  }
  const auto lo = disc_mesh(a, -0.03, n, true);
  for (const Triangle& t : lo) EXPECT_NEAR(t.normal().z, 1.0, 1e-12);
  const std::string stl = to_ascii_stl(lo, "end_lo");
  EXPECT_EQ(stl.rfind("solid end_lo\n", 0), 0u);
  EXPECT_NE(stl.find("endsolid end_lo"), std::string::npos);
}

TEST(LiggghtsMesh, PlaneIsCutToTheBox) {
  const PlaneDef floor{{0, -0.01, 0}, {0, 1, 0}};
  const auto tris = plane_mesh(floor, {-1, -1, -1}, {1, 1, 1});
  ASSERT_EQ(tris.size(), 4u);  // a square: fan of four triangles around its centre
  double area = 0;
  for (const Triangle& t : tris) {
    EXPECT_NEAR(t.normal().y, 1.0, 1e-12);
    area += 0.5 * norm(cross(t.b - t.a, t.c - t.a));
    EXPECT_NEAR(t.a.y, -0.01, 1e-15);
  }
  EXPECT_NEAR(area, 4.0, 1e-12);
  EXPECT_TRUE(plane_mesh({{0, 5, 0}, {0, 1, 0}}, {-1, -1, -1}, {1, 1, 1}).empty());
}

}  // namespace
}  // namespace drumsim::liggghts
