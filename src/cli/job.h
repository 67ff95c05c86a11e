// One run of one scene through one backend: prepare (or reuse a shared settled packing), attach
// the observers (trajectory, analysis, frames), rotate, write every output into a directory.
// Shared by `drumsim run`, `drumsim compare` and `drumsim sweep`.
#pragma once
#include <atomic>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scene.h"
#include "sim/prepare.h"

namespace drumsim {

// Makes a command's output directory (ensure_output_dir: InputError when impossible) and, if it
// was not there before, removes it again unless disarmed once the setup is done (exit 2 writes
// nothing), with the parent directories it had to make. A directory that existed is never
// removed.
class UndoNewDirectory {
 public:
  explicit UndoNewDirectory(std::string dir);
  ~UndoNewDirectory();
  UndoNewDirectory(const UndoNewDirectory&) = delete;
  UndoNewDirectory& operator=(const UndoNewDirectory&) = delete;
  void disarm() { armed_ = false; }
  bool created() const { return created_; }  // the directory did not exist before

 private:
  std::string dir_;
  void remove_made();
  std::vector<std::filesystem::path> made_;  // the path's directories that did not exist, outer first
  bool created_ = false, armed_ = false;
};

struct JobOptions {
  std::string backend = "dem";
  std::string out_dir;
  int threads = 1;
  int procs = 1;             // LIGGGHTS: MPI processes
  bool export_only = false;  // LIGGGHTS: write the deck into <out_dir>/liggghts, run nothing
  bool keep_dumps = false;   // LIGGGHTS: keep every dump frame
  std::string liggghts_walls = "primitive";  // LIGGGHTS: "primitive" | "mesh"
  bool progress = true;
  bool quiet = false;    // no informational lines on stderr
  bool frames = true;    // PNG frames/snapshot when the renderer is built
  bool video = false;    // also an MP4 of the frames through ffmpeg (needs frame_interval > 0)
  const std::atomic<bool>* stop = nullptr;
};

// Creates out_dir (InputError when impossible). Returns the summary that was written; when the
// run was interrupted (options.stop), writes a checkpoint and returns {"interrupted": true}.
// With `resume_payload`, continues the checkpointed run in out_dir instead of starting fresh.
nlohmann::json run_job(const Scene& scene, const Prepared& prepared, const JobOptions& options,
                       const std::vector<std::uint8_t>* resume_payload = nullptr);

// Rebuilds what run_job needs to resume the run in `dir` (scene.resolved.toml, initial.csv,
// checkpoint.bin): fills scene and prepared, returns the checkpoint payload.
std::vector<std::uint8_t> load_resume(const std::string& dir, Scene& scene, Prepared& prepared,
                                      std::string& backend);

// Throws InputError for options the chosen backend does not take (before settling, so that a
// typo costs nothing).
void check_job_options(const JobOptions& o);

// Throws InputError for what backend `name` refuses in this model (its check_settings: Bullet's
// step, LIGGGHTS' unsupported laws) and, when it `runs` (not --export-only), a checkpoint
// interval it cannot honour: before settling (prepare's BeforeSettle), where run_job would
// find them only after it.
void check_backend_settings(const Scene& scene, const Model& model, const std::string& name,
                            bool runs = true);

// Prepares with a settling progress line on stderr when it is a terminal.
Prepared prepare_with_progress(const Scene& scene, bool progress, bool quiet,
                               const std::atomic<bool>* stop = nullptr,
                               const BeforeSettle& before_settle = {});

// Creates a directory (and parents) and checks it is writable; InputError otherwise.
void ensure_output_dir(const std::string& dir);

// --out of `command` ("sweep" or "compare") onto an existing directory of another command's
// output — a run's (scene.resolved.toml), a compare's (compare.json), a sweep's (study.json) —
// is an InputError: their files would be mixed with that output's.
void refuse_other_output(const std::string& out, const std::string& command);

// Statistics that came out empty (no spray zone in any sample, or no tablet ever sprayed): a
// warning on stderr saying why, also with --quiet. For run and analyze alike.
void warn_if_nothing_sprayed(const nlohmann::json& summary);

// The run's statistics in a few lines for a reader (stderr): surface time and its spread, the
// unsprayed fraction, circulation time, repose angle, and how CoV falls with time. Nothing when
// the summary has no analysis. For run and analyze alike (not with --quiet).
void print_results(const nlohmann::json& summary);

}  // namespace drumsim
