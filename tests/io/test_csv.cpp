// Initial-state and trajectory CSV: round trip and bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "io/tablet_csv.h"

namespace drumsim {
namespace {

std::string temp_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("drumsim_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string error_of(const std::string& text) {
  try {
    read_initial_csv(temp_file("bad.csv", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(InitialCsv, ReadsEveryColumn) {
  const TabletSet t = read_initial_csv(temp_file(
      "ok.csv", "id,x,y,z,vx,vy,vz,wx,wy,wz,r\n7,0.1,0.2,0.3,1,2,3,4,5,6,0.002\n"));
  ASSERT_EQ(t.size(), 1);
  EXPECT_EQ(t.id[0], 7);
  EXPECT_DOUBLE_EQ(t.pos[2], 0.3);
  EXPECT_DOUBLE_EQ(t.vel[1], 2);
  EXPECT_DOUBLE_EQ(t.omega[2], 6);
  EXPECT_DOUBLE_EQ(t.radius[0], 0.002);
}

TEST(InitialCsv, BadInputNamesLineAndColumn) {
  const std::string h = "id,x,y,z,vx,vy,vz,wx,wy,wz,r\n";
  EXPECT_NE(error_of("").find("empty file"), std::string::npos);
  EXPECT_NE(error_of("id,x,y\n").find("expected header"), std::string::npos);
  EXPECT_NE(error_of(h).find("no tablets"), std::string::npos);
  EXPECT_NE(error_of(h + "0,nan,0,0,0,0,0,0,0,0,0.002\n").find(":2: column 'x'"),
            std::string::npos);
  EXPECT_NE(error_of(h + "0,0,0,0,inf,0,0,0,0,0,0.002\n").find("column 'vx'"), std::string::npos);
  EXPECT_NE(error_of(h + "0,0,0,0,0,0,0,0,0,0,-0.002\n").find("radius must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of(h + "0,0,0,0,0,0,0,0,0,0,0.002\n0,1,0,0,0,0,0,0,0,0,0.002\n")
                .find(":3: duplicate id 0 (first on line 2)"),
            std::string::npos);
  EXPECT_NE(error_of(h + "0,0,0,0,0,0\n").find("expected 11 columns"), std::string::npos);
  EXPECT_NE(error_of(h + "0,x,0,0,0,0,0,0,0,0,0.002\n").find("not a number"), std::string::npos);
  EXPECT_THROW(read_initial_csv("/nonexistent/x.csv"), InputError);
}

// tablets.initial_contacts: by tablet id, the spring on id's side (a pair written from the
// partner's side is negated onto the lower index's), walls by number; what was written reads back.
TEST(ContactsCsv, ReadsPairsAndWallsByIdAndWritesThemBack) {
  const std::vector<int> id = {10, 4, 7};  // tablet index -> id
  const ContactHistory h = read_contacts_csv(
      temp_file("contacts.csv", "kind,id,other,sx,sy,sz\n0,7,10,1e-6,2e-6,3e-6\n"
                                "1,4,2,-1e-7,0,5e-7\n"),
      id, 4);
  ASSERT_EQ(h.pairs.size(), 1u);
  EXPECT_EQ(h.pairs[0].i, 0);  // id 10
  EXPECT_EQ(h.pairs[0].j, 2);  // id 7
  EXPECT_EQ(h.pairs[0].spring[0], -1e-6);
  EXPECT_EQ(h.pairs[0].spring[2], -3e-6);
  ASSERT_EQ(h.walls, 4);
  ASSERT_EQ(h.wall_springs.size(), 3u * 4 * 3);
  EXPECT_EQ(h.wall_springs[3 * (4 * 1 + 2)], -1e-7);  // tablet index 1 (id 4), wall 2
  EXPECT_EQ(h.wall_springs[3 * (4 * 1 + 2) + 2], 5e-7);
  const std::string path =
      (std::filesystem::temp_directory_path() / "drumsim_test_contacts_back.csv").string();
  write_contacts_csv(path, h, id);
  const ContactHistory back = read_contacts_csv(path, id, 4);
  ASSERT_EQ(back.pairs.size(), 1u);
  EXPECT_EQ(back.pairs[0].spring[1], h.pairs[0].spring[1]);
  EXPECT_EQ(back.wall_springs, h.wall_springs);
}

TEST(ContactsCsv, BadInputNamesLineAndColumn) {
  const std::string head = "kind,id,other,sx,sy,sz\n";
  auto error = [](const std::string& text) {
    try {
      read_contacts_csv(temp_file("bad_contacts.csv", text), std::vector<int>{0, 1, 2}, 3);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("id,x\n").find("expected header"), std::string::npos);
  EXPECT_NE(error(head + "0,5,1,0,0,0\n").find(":2: column 'id': 5 is no tablet"),
            std::string::npos);
  EXPECT_NE(error(head + "0,1,1,0,0,0\n").find("column 'other': 1 is the tablet itself"),
            std::string::npos);
  EXPECT_NE(error(head + "1,1,3,0,0,0\n").find("column 'other': wall 3 (the scene has walls 0..2)"),
            std::string::npos);
  EXPECT_NE(error(head + "2,1,0,0,0,0\n").find("column 'kind': 2"), std::string::npos);
  EXPECT_NE(error(head + "0,0,1,0,0,0\n0,1,0,1,0,0\n").find(":3: the contact of tablets 1 and 0 "
                                                           "is given twice"),
            std::string::npos);
  EXPECT_NE(error(head + "0,0,1,nan,0,0\n").find("column 'sx'"), std::string::npos);
  EXPECT_THROW(read_contacts_csv("/nonexistent/c.csv", std::vector<int>{0}, 3), InputError);
}

TEST(Trajectory, WriteThenReadGivesTheSameFrames) {
  const std::string path = (std::filesystem::temp_directory_path() / "drumsim_traj.csv").string();
  std::vector<int> id{0, 1};
  std::vector<double> pos{0.1, 0.2, 0.3, -0.1, -0.2, -0.3}, vel(6, 0.5), om(6, -1), r{0.002, 0.0015};
  {
    AtomicFile f(path);
    f.write(std::string(kTrajectoryHeader) + "\n");
    for (double t : {0.0, 0.05}) {
      FrameView v{t, 0, 2, id.data(), pos.data(), vel.data(), om.data(), r.data()};
      write_trajectory_frame(f, v, 17);
    }
    f.commit();
  }
  int frames = 0;
  read_trajectory_csv(path, [&](const Frame& fr) {
    EXPECT_EQ(fr.id, id);
    EXPECT_EQ(fr.pos, pos);
    EXPECT_EQ(fr.radius, r);
    ++frames;
  });
  EXPECT_EQ(frames, 2);
}

// An id twice in one frame is named by its lines; the same id in the next frame is fine.
TEST(Trajectory, AnIdTwiceInAFrameNamesBothLines) {
  const std::string head = "t,id,x,y,z,vx,vy,vz,wx,wy,wz,r\n";
  const std::string row0 = ",0,0,0,0,0,0,0,0,0,0,0.002\n", row1 = ",1,0,0,0,0,0,0,0,0,0,0.002\n";
  const std::string path =
      temp_file("dup_traj.csv", head + "0" + row0 + "0" + row1 + "0.05" + row0 + "0.05" + row1 +
                                    "0.05" + row0);
  int frames = 0;
  std::string error = "(no error)";
  try {
    read_trajectory_csv(path, [&](const Frame&) { ++frames; });
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_EQ(frames, 1);  // the first frame was whole
  EXPECT_NE(error.find("dup_traj.csv:6: tablet id 0 appears twice in the frame at t = 0.05 s "
                       "(first on line 4)"),
            std::string::npos)
      << error;
}

// Disk full: a 64 kB tmpfs (needs root; skipped otherwise). The write fails with ENOSPC, the
// error names the file, and neither the file nor its temporary is left behind.
TEST(AtomicFile, DiskFullThrowsAndLeavesNothing) {
  const auto dir = std::filesystem::temp_directory_path() / "drumsim_full_fs";
  std::filesystem::create_directories(dir);
  const std::string mount = "mount -t tmpfs -o size=64k tmpfs " + dir.string() + " 2>/dev/null";
  if (std::system(mount.c_str()) != 0) GTEST_SKIP() << "cannot mount a small tmpfs (not root?)";
  const std::string path = (dir / "trajectory.csv").string();
  std::string message;
  try {
    AtomicFile f(path);
    for (int k = 0; k < 64; ++k) f.write(std::string(4096, 'x'));
    f.commit();
  } catch (const RunError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_EQ(std::system(("umount " + dir.string()).c_str()), 0);
}

TEST(AtomicFile, UnwritableDirectoryThrowsNamingTheFile) {
  try {
    write_file_atomic("/nonexistent-dir/summary.json", "{}");
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/summary.json"), std::string::npos);
  }
}

TEST(AtomicFile, UncommittedFileIsRemoved) {
  const std::string path = (std::filesystem::temp_directory_path() / "drumsim_uncommitted").string();
  {
    AtomicFile f(path);
    f.write("partial");
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

}  // namespace
}  // namespace drumsim
