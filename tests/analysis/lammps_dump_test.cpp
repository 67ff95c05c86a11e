// LAMMPS/LIGGGHTS dump reader (io/lammps_dump.h): column orders, radius or diameter, scaled
// coordinates, id sorting, and errors that name file:line.
#include "io/lammps_dump.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"

namespace drumsim {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "drumsim_" + name;
  std::ofstream(path) << text;
  return path;
}

std::vector<Frame> read_all(const std::string& path) {
  std::vector<Frame> frames;
  read_lammps_dump(path, [&](const Frame& f) { frames.push_back(f); });
  return frames;
}

// Expects an InputError whose message contains `where` (e.g. "file:line") and `what`.
void expect_error(const std::string& path, const std::string& where, const std::string& what) {
  try {
    read_all(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

constexpr const char* kTwoFrames =
    "ITEM: TIMESTEP\n"
    "100\n"
    "ITEM: NUMBER OF ATOMS\n"
    "3\n"
    "ITEM: BOX BOUNDS ff ff ff\n"
    "-0.03 0.03\n"
    "-0.03 0.03\n"
    "-0.03 0.03\n"
    "ITEM: ATOMS type diameter z id y x vx vy vz\n"
    "1 0.004 0.003 7 0.002 0.001 1 2 3\n"
    "1 0.004 0.006 2 0.005 0.004 4 5 6\n"
    "1 0.003 0.009 5 0.008 0.007 7 8 9\n"
    "ITEM: TIMESTEP\n"
    "200\n"
    "ITEM: TIME\n"
    "0.02\n"
    "ITEM: NUMBER OF ATOMS\n"
    "3\n"
    "ITEM: BOX BOUNDS ff ff ff\n"
    "-0.03 0.03\n"
    "-0.03 0.03\n"
    "-0.03 0.03\n"
    "ITEM: ATOMS id x y z radius\n"
    "5 0.1 0.2 0.3 0.0015\n"
    "2 0.4 0.5 0.6 0.002\n"
    "7 0.7 0.8 0.9 0.002\n";

TEST(LammpsDump, AnyColumnOrderDiameterAndIdSort) {
  const auto frames = read_all(write_temp("two.dump", kTwoFrames));
  ASSERT_EQ(frames.size(), 2u);
  const Frame& a = frames[0];
  EXPECT_EQ(a.t, 100.0);  // TIMESTEP, a step count
  EXPECT_EQ(a.id, (std::vector<int>{2, 5, 7}));
  EXPECT_EQ(a.pos,
            (std::vector<double>{0.004, 0.005, 0.006, 0.007, 0.008, 0.009, 0.001, 0.002, 0.003}));
  EXPECT_EQ(a.radius, (std::vector<double>{0.002, 0.0015, 0.002}));
  EXPECT_EQ(a.vel, (std::vector<double>{4, 5, 6, 7, 8, 9, 1, 2, 3}));
  EXPECT_TRUE(a.omega.empty());
  const Frame& b = frames[1];
  EXPECT_EQ(b.t, 200.0);
  EXPECT_EQ(b.id, (std::vector<int>{2, 5, 7}));
  EXPECT_EQ(b.radius, (std::vector<double>{0.002, 0.0015, 0.002}));
  EXPECT_TRUE(b.vel.empty());
}

TEST(LammpsDump, ScaledCoordinatesUseTheBox) {
  const auto frames = read_all(write_temp("scaled.dump",
                                          "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\n"
                                          "ITEM: BOX BOUNDS pp pp pp\n-1 1\n0 4\n2 3\n"
                                          "ITEM: ATOMS id xs ys zs radius\n1 0.5 0.25 1 0.1\n"));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].pos, (std::vector<double>{0.0, 1.0, 3.0}));
}

TEST(LammpsDump, ErrorsNameFileAndLine) {
  const std::string no_radius =
      write_temp("noradius.dump",
                 "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: ATOMS id x y z\n1 0 0 0\n");
  expect_error(no_radius, "noradius.dump:5", "neither a 'radius' nor a 'diameter'");
  const std::string bad_number =
      write_temp("badnum.dump",
                 "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: ATOMS id x y z radius\n"
                 "1 0 0 0 0.002\n2 0 zero 0 0.002\n");
  expect_error(bad_number, "badnum.dump:7", "'zero' is not a number");
  const std::string truncated =
      write_temp("short.dump",
                 "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n3\nITEM: ATOMS id x y z radius\n"
                 "1 0 0 0 0.002\n");
  expect_error(truncated, "short.dump:6", "file ends");
  const std::string dup =
      write_temp("dup.dump",
                 "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: ATOMS id x y z radius\n"
                 "1 0 0 0 0.002\n1 1 0 0 0.002\n");
  expect_error(dup, "dup.dump:7", "duplicate atom id 1");
  expect_error(write_temp("csv.dump", "t,id,x\n"), "csv.dump:1", "expected 'ITEM: TIMESTEP'");
  expect_error(testing::TempDir() + "drumsim_missing.dump", "drumsim_missing.dump", "cannot open");
}

TEST(LammpsDump, DetectsDumpsAgainstCsv) {
  EXPECT_TRUE(looks_like_lammps_dump(write_temp("detect.dump", "\nITEM: TIMESTEP\n0\n")));
  EXPECT_FALSE(looks_like_lammps_dump(write_temp("detect.csv", "t,id,x,y,z\n")));
}

}  // namespace
}  // namespace drumsim
