// The streaming engine (coating_analysis.h) on synthetic frames: a tablet crossing a fixed
// beam gives the expected events; the renderer API; the analysis start; a changed tablet set.
#include "analysis/coating_analysis.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"

namespace drumsim {
namespace {

// A fixed vertical beam of radius 8 mm at the origin; tablet 0 slides along x through it,
// tablet 1 rests far outside, tablet 2 sits under tablet 0's path (hidden while 0 is above).
Scene beam_scene() {
  Scene s;
  s.spray.center_mode = SprayCenter::kPoint;
  s.spray.center = {0, 0, 0};
  s.spray.direction_mode = SprayDirection::kVector;
  s.spray.direction = {0, -1, 0};
  s.analysis.alpha_trace_ids = {0, 42};
  return s;
}

struct Frames {
  std::vector<int> id{0, 1, 2};
  std::vector<double> pos, radius{0.002, 0.002, 0.002};
  FrameView at(double t, double x0) {
    pos = {x0, 0, 0, 0.02, 0, 0.02, 0, -0.004, 0};
    FrameView f;
    f.t = t, f.n = 3, f.id = id.data(), f.pos = pos.data(), f.radius = radius.data();
    return f;
  }
};

// No trace ids: the three highest tablets within the zone's radius (8 mm) of the axial middle,
// highest first, chosen at the first frame and kept; the summary names them.
TEST(CoatingAnalysis, WithoutTraceIdsTheHighestTabletsNearTheMiddleAreTraced) {
  Scene scene = beam_scene();
  scene.analysis.alpha_trace_ids.clear();
  CoatingAnalysis a(scene);
  // ids 10..15: (y, z) = near the middle at heights -0.02, -0.01, 0, -0.005; far out at y = 0.01
  // (z = 0.02) and at the middle's edge beyond the zone (z = 0.009, y = 0.005).
  std::vector<int> id{10, 11, 12, 13, 14, 15};
  std::vector<double> pos{0, -0.02, 0.001, 0, -0.01, -0.002, 0, 0.0, 0.007,
                          0, -0.005, 0,     0, 0.01, 0.02,    0, 0.005, 0.009};
  std::vector<double> radius(6, 0.002);
  FrameView f;
  f.n = 6, f.id = id.data(), f.pos = pos.data(), f.radius = radius.data();
  for (int k = 0; k < 3; ++k) {
    f.t = 0.01 * k;
    a.add_frame(f);
    pos[3 * 0 + 1] = 0.05;  // tablet 10 rises later: the choice stays
  }
  EXPECT_EQ(a.report().trace_ids, (std::vector<int>{12, 13, 11}));
  ASSERT_EQ(a.alpha_trace().size(), 9u);
  EXPECT_EQ(a.alpha_trace()[0].id, 12);
}

TEST(CoatingAnalysis, TabletCrossingAFixedBeam) {
  CoatingAnalysis a(beam_scene());
  Frames fr;
  // x0 from -20 mm to +20 mm in 1 mm steps every 0.01 s: alpha > 0.5 while |x0| < 8 mm
  // (centre inside the circle, more than half the disk in), i.e. x0 = -7..7 mm: 15 samples.
  for (int k = 0; k <= 40; ++k) a.add_frame(fr.at(0.01 * k, -0.020 + 0.001 * k));
  const EventCounter& e = a.events();
  EXPECT_EQ(e.events()[0], 1);
  EXPECT_NEAR(e.surface_time()[0], 0.15, 1e-12);
  EXPECT_EQ(e.events()[1], 0);
  // Tablet 2 is on the beam axis under the path: visible (alpha 1) except while 0 covers it.
  EXPECT_EQ(e.events()[2], 2);
  // Renderer API: the last frame's alpha and the accumulated times, indexed like the frame.
  ASSERT_EQ(a.alpha().size(), 3u);
  EXPECT_EQ(a.alpha()[0], 0.0);
  EXPECT_EQ(a.alpha()[2], 1.0);
  EXPECT_EQ(a.surface_time()[0], e.surface_time()[0]);
  EXPECT_TRUE(a.spray_zone().valid);
  // alpha_trace: id 0 at every sample; id 42 does not exist and is reported.
  EXPECT_EQ(a.alpha_trace().size(), 41u);
  const CoatingReport r = a.report();
  EXPECT_EQ(r.missing_trace_ids, std::vector<int>{42});
  EXPECT_NEAR(r.stats.fraction_never_sprayed, 1.0 / 3, 1e-12);
  EXPECT_NEAR(r.zone_fraction_of_length, 0.016 / 0.060, 1e-12);
}

TEST(CoatingAnalysis, StartOffsetSkipsEarlySamples) {
  Scene s = beam_scene();
  s.analysis.start = 0.2;  // the crossing is over by then (x0 > 8 mm after t = 0.28 s)
  CoatingAnalysis a(s);
  Frames fr;
  for (int k = 0; k <= 40; ++k) a.add_frame(fr.at(0.01 * k, -0.020 + 0.001 * k));
  EXPECT_NEAR(a.events().surface_time()[0], 0.08, 1e-12);  // x0 = 0..7 mm: t = 0.20..0.27
  EXPECT_NEAR(a.events().window(), 0.2, 1e-12);
}

TEST(CoatingAnalysis, ChangedTabletSetIsAnInputError) {
  CoatingAnalysis a(beam_scene());
  Frames fr;
  a.add_frame(fr.at(0, 0));
  fr.id[1] = 9;
  EXPECT_THROW(a.add_frame(fr.at(0.01, 0)), InputError);
  fr.id[1] = 1;
  EXPECT_THROW(a.add_frame(fr.at(0.0, 0)), InputError);  // time does not increase
}

// The first frame fixes the tablets: none, or an id twice, is an input error (a dump with
// NUMBER OF ATOMS 0 or a CSV with a repeated id gave statistics of nothing, or two rows for one
// tablet).
TEST(CoatingAnalysis, AFirstFrameWithoutTabletsOrWithAnIdTwiceIsAnInputError) {
  Frames fr;
  FrameView empty = fr.at(0, 0);
  empty.n = 0;
  CoatingAnalysis a(beam_scene());
  EXPECT_THROW(a.add_frame(empty), InputError);
  fr.id[2] = 0;
  CoatingAnalysis b(beam_scene());
  try {
    b.add_frame(fr.at(0, 0));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tablet id 0 appears twice"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace drumsim
