// Reading LIGGGHTS `dump custom` frames: columns by name, several frames per file, errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "backends/liggghts/dump_frame.h"
#include "core/error.h"

namespace drumsim::liggghts {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("drumsim-dump-" + std::to_string(getpid()) + "-" + name);
  std::ofstream(p) << text;
  return p.string();
}

constexpr const char* kTwoFrames =
    "ITEM: TIMESTEP\n23\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n"
    "-0.0355 0.0355\n-0.0355 0.0355\n-0.0355 0.0355\n"
    "ITEM: ATOMS x y z id type radius vx vy vz omegax omegay omegaz\n"
    "0.001 -0.02 0.003 1 1 0.002 0.1 0.2 0.3 1 2 3\n"
    "-1.5e-3 -2.5e-2 1e-2 5 1 0.0021 -0.1 -0.2 -0.3 -1 -2 -3\n"
    "ITEM: TIMESTEP\n46\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n"
    "0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n9 0.5 0.25 0.125\n";

TEST(LiggghtsDump, ReadsColumnsByNameFrameByFrame) {
  const std::string path = write_temp("two.liggghts", kTwoFrames);
  std::vector<std::int64_t> steps;
  std::vector<Frame> frames;
  read_dump_frames(path, [&](const Frame& f, std::int64_t step) {
    frames.push_back(f);
    steps.push_back(step);
  });
  std::filesystem::remove(path);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(steps, (std::vector<std::int64_t>{23, 46}));
  const Frame& a = frames[0];
  EXPECT_EQ(a.id, (std::vector<int>{1, 5}));
  EXPECT_EQ(a.radius, (std::vector<double>{0.002, 0.0021}));
  EXPECT_EQ(a.pos, (std::vector<double>{0.001, -0.02, 0.003, -1.5e-3, -2.5e-2, 1e-2}));
  EXPECT_EQ(a.vel, (std::vector<double>{0.1, 0.2, 0.3, -0.1, -0.2, -0.3}));
  EXPECT_EQ(a.omega, (std::vector<double>{1, 2, 3, -1, -2, -3}));
  // A frame without velocities or radii has them empty / zero.
  const Frame& b = frames[1];
  EXPECT_EQ(b.id, (std::vector<int>{9}));
  EXPECT_TRUE(b.vel.empty());
  EXPECT_TRUE(b.omega.empty());
  EXPECT_EQ(b.pos, (std::vector<double>{0.5, 0.25, 0.125}));
}

TEST(LiggghtsDump, TruncatedOrMalformedFramesAreErrorsNamingTheLine) {
  std::string text = kTwoFrames;
  text = text.substr(0, text.find("-1.5e-3"));  // the first frame loses its second atom
  const std::string path = write_temp("cut.liggghts", text);
  try {
    read_dump_frames(path, [](const Frame&, std::int64_t) {});
    ADD_FAILURE() << "no error for a truncated frame";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":10:"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  const std::string bad = write_temp("bad.liggghts", "ITEM: TIMESTEP\nx\n");
  EXPECT_THROW(read_dump_frames(bad, [](const Frame&, std::int64_t) {}), RunError);
  std::filesystem::remove(bad);
  EXPECT_THROW(read_dump_frames("/nonexistent/dump", [](const Frame&, std::int64_t) {}),
               RunError);
}

}  // namespace
}  // namespace drumsim::liggghts
