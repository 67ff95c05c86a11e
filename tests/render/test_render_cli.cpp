// `drumsim render` and the frames of `drumsim run`, end to end on tiny hand-written runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "common/files.h"
#include "common/run_cli.h"
#include "render/png_writer.h"
#include "render/video.h"

namespace fs = std::filesystem;

namespace {

using Result = drumsim::test::CliResult;
// No display: the renderer must not need one.
Result drumsim(const std::string& args, const std::string& env = "") {
  return drumsim::test::run_drumsim(args, "env -u DISPLAY " + env);
}

fs::path scratch(const std::string& name) {
  return drumsim::test::fresh_dir("drumsim_render_" + name);
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A saved run: a scene and three frames of five tablets at the bottom of the drum.
fs::path fake_run(const std::string& name) {
  const fs::path d = scratch(name);
  write(d / "scene.resolved.toml", "[tablets]\ncount = 5\n[render]\nwidth = 96\nheight = 72\n");
  std::string csv = "t,id,x,y,z,vx,vy,vz,wx,wy,wz,r\n";
  for (double t : {0.0, 0.05, 0.1})
    for (int i = 0; i < 5; ++i)
      csv += std::to_string(t) + "," + std::to_string(i) + "," + std::to_string(-0.01 + 0.005 * i) +
             ",-0.026,0,0.1,0,0,0,0,0,0.002\n";
  write(d / "trajectory.csv", csv);
  return d;
}

TEST(RenderCli, SnapshotOfTheLastFrameWithTheSceneSize) {
  const fs::path d = fake_run("snap");
  const Result r =
      drumsim("render " + d.string() + " --color speed --out " + (d / "x.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("t = 0.100 s"), std::string::npos) << r.output;
  const drumsim::Image img = drumsim::read_png((d / "x.png").string());
  EXPECT_EQ(img.width, 96);
  EXPECT_EQ(img.height, 72);
}

TEST(RenderCli, TimeSizeCameraAndDefaultName) {
  const fs::path d = fake_run("time");
  const Result r = drumsim("render " + (d / "trajectory.csv").string() +
                           " --time 0.04 --camera oblique --color id --size 64x48");
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path out = d / "render_oblique_id_t0.05.png";
  ASSERT_TRUE(fs::exists(out)) << r.output;
  EXPECT_EQ(drumsim::read_png(out.string()).width, 64);
}

// A --time far past the run gives the last frame: the distances to 1e17 round alike, and the
// first frame used to win the tie (1e15 picked a middle one).
TEST(RenderCli, ATimePastTheRunGivesTheLastFrame) {
  const fs::path d = fake_run("late");
  for (const char* t : {"1e9", "1e15", "1e17", "1e308"}) {
    const Result r = drumsim("render " + d.string() + " --time " + t + " --out " +
                             (d / "late.png").string());
    ASSERT_EQ(r.code, 0) << t << ": " << r.output;
    EXPECT_NE(r.output.find("t = 0.100 s"), std::string::npos) << t << ": " << r.output;
  }
}

// --out for one frame names a file: a directory, or a missing parent directory, is exit 2
// before anything is drawn (it failed at the final rename, exit 1, as "run failed").
TEST(RenderCli, AnOutputPathThatCannotBeWrittenIsRefusedFirst) {
  const fs::path d = fake_run("outpath");
  const Result dir = drumsim("render " + d.string() + " --out " + d.string());
  EXPECT_EQ(dir.code, 2) << dir.output;
  EXPECT_NE(dir.output.find("is a directory; --out names the PNG file"), std::string::npos)
      << dir.output;
  const Result parent = drumsim("render " + d.string() + " --out " + (d / "no" / "x.png").string());
  EXPECT_EQ(parent.code, 2) << parent.output;
  EXPECT_NE(parent.output.find("no directory"), std::string::npos) << parent.output;
  // A directory where nothing can be created (failed after the drawing, exit 1).
  const Result proc = drumsim("render " + d.string() + " --out /proc/drumsim_x.png");
  EXPECT_EQ(proc.code, 2) << proc.output;
  EXPECT_NE(proc.output.find("--out /proc/drumsim_x.png: cannot write there"), std::string::npos)
      << proc.output;
}

// Ctrl-C during --all stops after the frame being drawn, exit 130, and the frames written go
// again (it drew every frame and exited 0, 2026-12-17 audit).
TEST(RenderCli, AllFramesStopOnCtrlC) {
  const fs::path d = fake_run("allint");
  {
    std::ofstream csv(d / "trajectory.csv", std::ios::app);
    for (int k = 3; k < 3000; ++k)
      for (int i = 0; i < 5; ++i)
        csv << 0.05 * k << "," << i << "," << -0.01 + 0.005 * i << ",-0.026,0,0.1,0,0,0,0,0,0.002\n";
  }
  const pid_t pid = drumsim::test::spawn_drumsim(
      {"render", d.string(), "--all", "--out", (d / "seq").string(), "--quiet"});
  for (int k = 0; k < 2000 && !fs::exists(d / "seq" / "frame_000002.png"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(d / "seq" / "frame_000002.png")) << "no frames within 10 s";
  kill(pid, SIGINT);
  EXPECT_EQ(drumsim::test::wait_exit(pid), 130);
  EXPECT_FALSE(fs::exists(d / "seq"));
}

// --out for one frame must end in .png: `--out RUN/trajectory.csv` (or the scene) replaced the
// run's own file with a PNG and exited 0.
TEST(RenderCli, AnOutputThatIsNotAPngIsRefused) {
  const fs::path d = fake_run("notpng");
  const std::string before = drumsim::test::read_text(d / "trajectory.csv");
  for (const char* f : {"trajectory.csv", "scene.resolved.toml", "x.jpg"}) {
    const Result r = drumsim("render " + d.string() + " --out " + (d / f).string());
    EXPECT_EQ(r.code, 2) << f << ": " << r.output;
    EXPECT_NE(r.output.find("ending in .png"), std::string::npos) << r.output;
  }
  EXPECT_EQ(drumsim::test::read_text(d / "trajectory.csv"), before);
  EXPECT_FALSE(fs::exists(d / "x.jpg"));
  EXPECT_EQ(drumsim("render " + d.string() + " --out " + (d / "y.PNG").string()).code, 0);
  // Nor the run's own pictures, which it overwrote with other sizes and times.
  fs::create_directories(d / "frames");
  write(d / "final.png", "the run's");
  write(d / "frames" / "frame_000000.png", "the run's");
  for (const std::string& out : {std::string(" --out ") + (d / "final.png").string(),
                                 " --out " + (d / "frames" / "frame_000000.png").string(),
                                 " --all --out " + (d / "frames").string()}) {
    const Result r = drumsim("render " + d.string() + out);
    EXPECT_EQ(r.code, 2) << out << ": " << r.output;
    EXPECT_NE(r.output.find("which render does not replace"), std::string::npos) << r.output;
  }
  EXPECT_EQ(drumsim::test::read_text(d / "final.png"), "the run's");
  EXPECT_EQ(drumsim::test::read_text(d / "frames" / "frame_000000.png"), "the run's");
}

// --all on a trajectory that fails part-way (the fourth frame has other tablets): exit 2, the
// error names the file, and neither the frames drawn before nor the directory it made are left.
TEST(RenderCli, AllFramesLeaveNothingBehindOnAnError) {
  const fs::path d = fake_run("allbad");
  {
    std::ofstream(d / "trajectory.csv", std::ios::app)
        << "0.15,7,0,-0.026,0,0,0,0,0,0,0,0.002\n";
  }
  const Result r = drumsim("render " + d.string() + " --all --out " + (d / "seq").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find((d / "trajectory.csv").string() + ": frame at t = 0.15"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(d / "seq"));
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "keep.txt") << "x";
  EXPECT_EQ(drumsim("render " + d.string() + " --all --out " + (d / "mine").string()).code, 2);
  EXPECT_TRUE(fs::exists(d / "mine" / "keep.txt"));
  EXPECT_FALSE(fs::exists(d / "mine" / "frame_000000.png"));
}

TEST(RenderCli, AllFramesIntoADirectory) {
  const fs::path d = fake_run("all");
  const Result r =
      drumsim("render " + d.string() + " --all --camera nozzle --out " + (d / "seq").string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"frame_000000.png", "frame_000001.png", "frame_000002.png"})
    EXPECT_TRUE(fs::exists(d / "seq" / f)) << f;
  EXPECT_FALSE(fs::exists(d / "seq" / "frame_000003.png"));
  EXPECT_NE(r.output.find("frames/s"), std::string::npos);
}

TEST(RenderCli, BadInputsExitTwo) {
  const fs::path d = fake_run("bad");
  EXPECT_EQ(drumsim("render " + d.string() + " --camera sideways").code, 2);
  EXPECT_EQ(drumsim("render " + d.string() + " --size 12").code, 2);
  EXPECT_NE(drumsim("render " + d.string() + " --out ''").output.find("--out: must not be empty"),
            std::string::npos);
  // NaN and infinity used to render some frame (t = 0.5 s, t = 0) and exit 0.
  for (const char* t : {"nan", "inf", "-1"}) {
    const Result bad = drumsim("render " + d.string() + " --time " + t);
    EXPECT_EQ(bad.code, 2) << t;
    EXPECT_NE(bad.output.find("--time: expected a finite number >= 0"), std::string::npos)
        << bad.output;
  }
  EXPECT_EQ(drumsim("render " + (d / "none.csv").string()).code, 2);
  EXPECT_EQ(drumsim("render " + d.string() + " --video").code, 2);  // needs --all
  fs::remove(d / "scene.resolved.toml");
  const Result r = drumsim("render " + d.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--scene"), std::string::npos) << r.output;
}

TEST(RenderCli, VideoWithoutFfmpegSaysSo) {
  if (!drumsim::find_ffmpeg().empty()) GTEST_SKIP() << "ffmpeg is installed";
  const fs::path d = fake_run("video");
  const Result r = drumsim("render " + d.string() + " --all --video");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("ffmpeg"), std::string::npos) << r.output;
}

TEST(RenderCli, VideoGoesThroughTheFfmpegCommand) {
  // A stand-in ffmpeg that records its arguments and writes its output file.
  const fs::path d = fake_run("fakeffmpeg");
  fs::create_directories(d / "bin");
  write(d / "bin" / "ffmpeg", "#!/bin/sh\necho \"$@\" > \"" + (d / "args.txt").string() +
                                  "\"\nfor a; do last=$a; done\necho fake > \"$last\"\n");
  fs::permissions(d / "bin" / "ffmpeg", fs::perms::owner_all);
  const Result r = drumsim("render " + d.string() + " --all --video --out " + (d / "seq").string(),
                           "PATH=" + (d / "bin").string() + ":/usr/bin:/bin");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "seq" / "video.mp4"));
  EXPECT_FALSE(fs::exists(d / "seq" / "video.mp4.tmp.mp4"));
  std::ifstream in(d / "args.txt");
  std::string args((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(args.find("frame_%06d.png"), std::string::npos) << args;
  EXPECT_NE(args.find("-framerate 20"), std::string::npos) << args;  // frames 0.05 s apart
}

TEST(RunFrames, FramesAtTheIntervalAndAFinalSnapshot) {
  const fs::path d = scratch("run");
  std::string csv = "id,x,y,z,vx,vy,vz,wx,wy,wz,r\n";
  // Six tablets just clear of the drum wall (R = 30 mm), in a row along the axis.
  for (int i = 0; i < 6; ++i)
    csv += std::to_string(i) + ",0,-0.0279," + std::to_string(-0.0125 + 0.005 * i) +
           ",0,0,0,0,0,0,0.002\n";
  write(d / "t.csv", csv);
  write(d / "s.toml",
        "[tablets]\ninitial = \"" + (d / "t.csv").string() +
            "\"\n[simulation]\nduration = 0.01\n[output]\nframe_interval = 0.005\n"
            "trajectory_interval = 0\n[render]\nwidth = 80\nheight = 60\ncamera = \"oblique\"\n");
  const Result r = drumsim("run " + (d / "s.toml").string() + " --out " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "out" / "frames" / "frame_000000.png"));
  EXPECT_TRUE(fs::exists(d / "out" / "frames" / "frame_000001.png"));
  EXPECT_TRUE(fs::exists(d / "out" / "final.png"));
  EXPECT_EQ(drumsim::read_png((d / "out" / "final.png").string()).width, 80);
  // The scene's default colour, coating, comes from the run's analysis.
  std::ifstream summary(d / "out" / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"render_color\": \"coating\""), std::string::npos) << text;
}

TEST(RunFrames, NoFrameIntervalStillWritesTheFinalSnapshot) {
  const fs::path d = scratch("final");
  write(d / "t.csv", "id,x,y,z,vx,vy,vz,wx,wy,wz,r\n0,0,-0.0279,0,0,0,0,0,0,0,0.002\n");
  write(d / "s.toml",
        "[tablets]\ninitial = \"" + (d / "t.csv").string() +
            "\"\n[simulation]\nduration = 0.002\n[render]\nwidth = 40\nheight = 30\n");
  const Result r = drumsim("run " + (d / "s.toml").string() + " -q --out " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "out" / "final.png"));
  EXPECT_FALSE(fs::exists(d / "out" / "frames"));
  EXPECT_EQ(
      drumsim("run " + (d / "s.toml").string() + " -q --video --out " + (d / "v").string()).code,
      2);
}

}  // namespace
