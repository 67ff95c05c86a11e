#include "cli/observers.h"

#include <ctime>
#include <memory>

#include "analysis/analysis_output.h"
#include "analysis/coating_analysis.h"
#include "io/atomic_file.h"
#include "io/tablet_csv.h"
#ifdef DRUMSIM_HAVE_RENDER
#include "cli/frame_observer.h"
#endif

namespace drumsim {
namespace {

// trajectory.csv: every tablet at output.trajectory_interval, committed at the end.
class TrajectoryObserver final : public RunObserver {
 public:
  TrajectoryObserver(const std::string& dir, double interval, int precision, bool resuming)
      : path_(dir + "/trajectory.csv"), interval_(interval), precision_(precision) {
    if (!resuming) {
      file_ = std::make_unique<AtomicFile>(path_);
      file_->write(std::string(kTrajectoryHeader) + "\n");
    }
  }
  const char* name() const override { return "trajectory"; }
  bool can_checkpoint() const override { return true; }
  void save(BlobWriter& w) override {
    w.put<std::int64_t>(file_->flush_offset());
    w.put(frames_);
  }
  void load(BlobReader& r) override {
    const auto offset = r.get<std::int64_t>();
    frames_ = r.get<int>();
    file_ = std::make_unique<AtomicFile>(AtomicFile::resume(path_, offset));
  }
  void suspend() override { file_->keep_temporary(); }
  double interval() const override { return interval_; }
  bool samples_the_end() const override { return true; }
  void on_sample(const Model& m, const State& s) override {
    write_trajectory_frame(*file_, view_of(m, s), precision_);
    ++frames_;
  }
  void on_finish(const Model&, const State&, const std::string&,
                 nlohmann::json& summary) override {
    file_->commit();
    summary["trajectory_frames"] = frames_;
  }

 private:
  std::string path_;
  std::unique_ptr<AtomicFile> file_;
  double interval_;
  int precision_;
  int frames_ = 0;
};

// Coating statistics: feeds every sample to the engine, writes its files and summary fields.
// A renderer observer can read the current alpha / surface time through engine().
class AnalysisObserver final : public RunObserver {
 public:
  explicit AnalysisObserver(const Scene& scene)
      : engine_(scene), interval_(scene.output.sample_interval) {}
  const CoatingAnalysis& engine() const { return engine_; }
  const char* name() const override { return "analysis"; }
  bool can_checkpoint() const override { return true; }
  void save(BlobWriter& w) override { engine_.save(w); }
  void load(BlobReader& r) override { engine_.load(r); }
  double interval() const override { return interval_; }
  bool samples_the_end() const override { return true; }  // the window is [0, T0]
  void on_start(const Model& m, const State& s) override {
    cpu_start_ = std::clock();
    const FrameView v = view_of(m, s);
    engine_.set_radii(v.radius, v.n);  // (not checkpointed; a resume at the end adds no frame)
  }
  void on_sample(const Model& m, const State& s) override { engine_.add_frame(view_of(m, s)); }
  void on_finish(const Model&, const State&, const std::string& dir,
                 nlohmann::json& summary) override {
    const double cpu = static_cast<double>(std::clock() - cpu_start_) / CLOCKS_PER_SEC;
    write_analysis_outputs(engine_, dir, summary);
    // Shares of the rotation phase: of its wall time, and of the process CPU time.
    const double wall = summary.value("wall_s", 0.0);
    const double busy_wall = summary["analysis_wall_s"], busy_cpu = summary["analysis_cpu_s"];
    if (wall > 0) summary["analysis_share_of_run"] = busy_wall / wall;
    if (cpu > 0) summary["analysis_cpu_share_of_run"] = busy_cpu / cpu;
  }

 private:
  CoatingAnalysis engine_;
  double interval_;
  std::clock_t cpu_start_ = 0;
};

}  // namespace

ObserverSet make_observers(const Scene& scene, const Model&, const std::string& dir,
                           const JobOptions& options, bool resuming) {
  ObserverSet set;
  auto analysis = std::make_unique<AnalysisObserver>(scene);
  // What a frame renderer colours by: current alpha and surface time, indexed like the State.
  [[maybe_unused]] const CoatingAnalysis* coating = &analysis->engine();
  set.add(std::move(analysis));
  if (scene.output.trajectory_interval > 0)
    set.add(std::make_unique<TrajectoryObserver>(dir, scene.output.trajectory_interval,
                                                 scene.output.trajectory_precision, resuming));
#ifdef DRUMSIM_HAVE_RENDER
  // Frames and the final snapshot; added after the analysis so it colours from this step.
  // Colours and the spray zone come from the analysis's latest sample (at most one
  // sample_interval older than the frame when the two intervals do not divide).
  if (options.frames)
    set.add(make_frame_observer(scene, dir, options, [coating](const Model&, const State&) {
      FrameColoring c;
      if (!coating->alpha().empty()) {
        c.scalars.alpha = coating->alpha().data();
        c.scalars.coating = coating->surface_time().data();
      }
      const SprayZone& z = coating->spray_zone();
      if (z.valid) c.spray = {true, z.center, z.direction, 2 * z.radius};
      return c;
    }));
#endif
  return set;
}

}  // namespace drumsim
