#include "cli/job.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <numeric>

#include "backends/backend.h"
#include "backends/liggghts/deck.h"
#include "cli/observers.h"
#include "core/blob.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/scene_io.h"
#include "io/checkpoint.h"
#include "io/tablet_csv.h"
#include "core/timestep.h"
#include "core/version.h"
#include "sim/runner.h"

namespace drumsim {

void ensure_output_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(dir + ": cannot create output directory" +
                     (ec ? ": " + ec.message() : std::string()));
  if (access(dir.c_str(), W_OK) != 0)
    throw InputError(dir + ": output directory is not writable");
}

void refuse_other_output(const std::string& out, const std::string& command) {
  struct Marker {
    const char* file;
    const char* kind;
  };
  std::error_code ec;
  for (const Marker& m : {Marker{"scene.resolved.toml", "run"}, Marker{"compare.json", "compare"},
                          Marker{"study.json", "sweep"}})
    if (m.kind != command && std::filesystem::exists(out + "/" + m.file, ec))
      throw InputError("--out " + out + ": a " + m.kind + "'s directory; a " + command +
                       " needs one of its own");
}

UndoNewDirectory::UndoNewDirectory(std::string dir) : dir_(std::move(dir)) {
  namespace fs = std::filesystem;
  // Only the directories this creates are its to remove: it makes the path one component at a
  // time and records those it made. ("Did not exist" is not enough: for new/../old, with no
  // new, neither new nor new/../old exists beforehand, and the undo removed old.)
  fs::path prefix;
  for (const fs::path& part : fs::path(dir_)) {
    if (part.empty()) continue;  // a trailing separator
    prefix /= part;
    if (part == "." || part == ".." || part == prefix.root_path()) continue;
    std::error_code ec;
    if (fs::create_directory(prefix, ec)) made_.push_back(prefix);
    if (ec) break;  // ensure_output_dir says why
  }
  created_ = !made_.empty() && made_.back() == prefix;
  armed_ = !made_.empty();
  try {
    ensure_output_dir(dir_);
  } catch (...) {
    remove_made();  // (a constructor that throws runs no destructor)
    throw;
  }
}

// The output directory with what was written into it, if this made it; then the parents this
// made, innermost first, if they are empty.
UndoNewDirectory::~UndoNewDirectory() { remove_made(); }

void UndoNewDirectory::remove_made() {
  if (!armed_) return;
  armed_ = false;
  std::error_code ec;
  for (auto it = made_.rbegin(); it != made_.rend(); ++it) {
    if (created_ && it == made_.rbegin()) {
      std::filesystem::remove_all(*it, ec);
    } else {
      std::filesystem::remove(*it, ec);  // fails, harmlessly, unless empty
    }
  }
}

void check_backend_settings(const Scene& scene, const Model& model, const std::string& name,
                            bool runs) {
  BackendOptions bopt;
  bopt.bullet = scene.bullet;
  const auto backend = make_backend(name, bopt);
  try {
    backend->check_settings(model);
  } catch (const InputError& e) {
    // The backend knows its key, not where it was given: the file, or the command line.
    if (e.key().empty()) throw;
    throw InputError(where_given(scene, {e.key()}) + e.what());
  }
  if (runs && scene.output.checkpoint_interval > 0 && !backend->can_checkpoint())
    throw InputError(where_given(scene, {"output.checkpoint_interval"}) +
                     "key 'output.checkpoint_interval': the " + name +
                     " backend cannot be checkpointed");
}

Prepared prepare_with_progress(const Scene& scene, bool progress, bool quiet,
                               const std::atomic<bool>* stop, const BeforeSettle& before_settle) {
  const bool show = progress && !quiet && isatty(STDERR_FILENO);
  auto last = std::chrono::steady_clock::now();
  Prepared p = prepare(scene, [&](double t, double vmax) {
    // Called every 0.02 s of settling: a stop request ends the run before anything is written.
    if (stop && stop->load()) throw Interrupted("while settling; nothing was written");
    const auto now = std::chrono::steady_clock::now();
    if (!show || now - last < std::chrono::milliseconds(500)) return;
    last = now;
    std::fprintf(stderr, "\r[settle] t = %.2f s  fastest tablet %.4f m/s (rest < %.3f) ", t,
                 vmax, kRestSpeed);
    std::fflush(stderr);
  }, before_settle);
  if (show) std::fprintf(stderr, "\n");
  if (!quiet) {
    std::fprintf(stderr, "drumsim: %d tablets, %s\n", p.model.n, p.timestep.describe().c_str());
    if (p.settle.performed) {
      char fill[64] = "";
      if (std::isfinite(p.settle.fill_fraction))
        std::snprintf(fill, sizeof fill, "; settled bulk fill %.3f", p.settle.fill_fraction);
      std::fprintf(stderr, "drumsim: settled in %.2f s (%s, fastest %.4f m/s)%s\n",
                   p.settle.time, p.settle.at_rest ? "at rest" : "NOT at rest: time limit",
                   p.settle.max_speed, fill);
    }
  }
  return p;
}

namespace {

// FNV-1a of a file's bytes (0 when unreadable): initial.csv as the run wrote it, so that a
// resume can tell that the packing it reads is the one the run started from.
std::uint64_t file_fingerprint(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))  // (read as an internal error, exit 1)
    throw InputError(path + ": is a directory; expected the run's initial tablets CSV");
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) return 0;
  return fnv1a(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

// What a resumed run's summary.json reports of the run before its checkpoint: the scene's name
// (scene.resolved.toml does not carry it) and the settling, which the resume does not repeat;
// and initial.csv's fingerprint (an edited one resumed with other radii, exit 0).
void put_run_record(BlobWriter& w, const std::string& scene_name, const SettleReport& settle,
                    std::uint64_t packing) {
  w.put(packing);
  w.put_string(scene_name);
  w.put<std::uint8_t>(settle.performed);
  w.put(settle.time);
  w.put<std::uint8_t>(settle.at_rest);
  w.put(settle.max_speed);
  w.put(settle.fill_fraction);
  w.put(settle.max_overlap_ratio);
  w.put(settle.wall_s);
}
void get_run_record(BlobReader& r, std::string& scene_name, SettleReport& settle,
                    std::uint64_t& packing) {
  packing = r.get<std::uint64_t>();
  scene_name = r.get_string();
  settle.performed = r.get<std::uint8_t>() != 0;
  settle.time = r.get<double>();
  settle.at_rest = r.get<std::uint8_t>() != 0;
  settle.max_speed = r.get<double>();
  settle.fill_fraction = r.get<double>();
  settle.max_overlap_ratio = r.get<double>();
  settle.wall_s = r.get<double>();
}

// Writes DIR/checkpoint.bin at output.checkpoint_interval (and on demand when interrupted).
class CheckpointObserver final : public RunObserver {
 public:
  CheckpointObserver(std::string path, double interval, std::uint64_t scene_hash,
                     const Backend& backend, std::vector<RunObserver*> others,
                     std::string scene_name, SettleReport settle)
      : path_(std::move(path)), interval_(interval), hash_(scene_hash), backend_(backend),
        others_(std::move(others)), scene_name_(std::move(scene_name)), settle_(settle) {}
  const char* name() const override { return "checkpoint"; }
  double interval() const override { return interval_; }
  void on_sample(const Model& m, const State& s) override {
    if (s.step > 0) write(m, s);
  }
  void on_finish(const Model&, const State&, const std::string&, nlohmann::json& summary) override {
    summary["checkpoints_written"] = written_;
  }
  void write(const Model& m, const State& s) {
    BlobWriter w;
    w.put(hash_);
    w.put_string(std::string(backend_.name()));
    w.put(m.dt);
    put_run_record(w, scene_name_, settle_, packing_);
    save_state(w, s);
    backend_.save(w);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(others_.size()));
    for (RunObserver* o : others_) {
      w.put_string(o->name());
      o->save(w);
    }
    write_checkpoint(path_, w.bytes());
    ++written_;
  }

 private:
  std::string path_;
  double interval_;
  std::uint64_t hash_;
  const Backend& backend_;
  std::vector<RunObserver*> others_;
  std::string scene_name_;
  SettleReport settle_;

 public:
  std::uint64_t packing_ = 0;  // initial.csv's fingerprint, once written (or resumed)

 private:
  int written_ = 0;
};

// What the LIGGGHTS backend must know of the run ahead: its length and where the runner stops
// (every multiple of an observer's interval), counted as run_rotation counts them.
LiggghtsOptions liggghts_options(const Scene& scene, const Model& model, const JobOptions& o,
                                 const std::vector<RunObserver*>& observers) {
  LiggghtsOptions l;
  l.work_dir = o.out_dir + "/liggghts";
  l.title = scene.name;
  l.procs = o.procs;
  l.export_only = o.export_only;
  l.keep_dumps = o.keep_dumps;
  if (o.liggghts_walls == "primitive")
    l.walls = LiggghtsWalls::kPrimitive;
  else if (o.liggghts_walls == "mesh")
    l.walls = LiggghtsWalls::kMesh;
  else
    throw InputError("--liggghts-walls: expected primitive or mesh, got '" + o.liggghts_walls +
                     "'");
  l.total_steps = std::max<std::int64_t>(1, std::llround(scene.simulation.duration / model.dt));
  std::int64_t finest = 0;  // the shortest interval, in steps
  for (const RunObserver* obs : observers)
    if (obs->interval() > 0) {
      const std::int64_t steps = std::max<std::int64_t>(1, std::llround(obs->interval() / model.dt));
      l.frame_every = std::gcd(l.frame_every, steps);
      finest = finest ? std::min(finest, steps) : steps;
    }
  // Intervals that are not multiples of one another in steps make the deck dump far more often
  // than any output samples (22 and 553 steps: every step, ~11,000 files per simulated second).
  if (finest > 0 && l.frame_every < finest) {  // (also with --quiet)
    const double frames = static_cast<double>(l.total_steps) / static_cast<double>(l.frame_every);
    std::fprintf(stderr,
                 "drumsim: warning: the LIGGGHTS deck dumps every %lld steps, not every %lld (the "
                 "outputs' intervals are not multiples of %lld steps of %.4g s): %.0f dump files. "
                 "Make output.trajectory_interval (and frame/checkpoint intervals) multiples of "
                 "%.6g s\n",
                 static_cast<long long>(l.frame_every), static_cast<long long>(finest),
                 static_cast<long long>(finest), model.dt, frames,
                 static_cast<double>(finest) * model.dt);
  }
  return l;
}

}  // namespace

std::vector<std::uint8_t> load_resume(const std::string& dir, Scene& scene, Prepared& prepared,
                                      std::string& backend) {
  const std::string scene_path = dir + "/scene.resolved.toml";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))  // (it said "scene.resolved.toml: not found")
    throw InputError(dir + ": no such run directory to resume");
  if (!std::filesystem::exists(scene_path, ec))
    throw InputError(dir + ": not a run's directory (it has no scene.resolved.toml) to resume");
  if (std::filesystem::exists(dir + "/summary.json", ec))  // (an interrupted run writes none)
    throw InputError(dir + ": this run is complete (it has its summary.json): nothing to resume");
  scene = load_scene(scene_path);
  std::vector<std::uint8_t> payload = read_checkpoint(dir + "/checkpoint.bin");
  BlobReader r(payload.data(), payload.size(), dir + "/checkpoint.bin");
  if (r.get<std::uint64_t>() != scene_identity(scene))
    throw InputError(dir + "/checkpoint.bin: the checkpoint belongs to another scene than " +
                     scene_path);
  backend = r.get_string();
  const double dt = r.get<double>();
  std::uint64_t packing = 0;
  get_run_record(r, scene.name, prepared.settle, packing);
  if (file_fingerprint(dir + "/initial.csv") != packing)
    throw InputError(dir + "/initial.csv: not the packing this run started from (changed since "
                     "it was written): it cannot be resumed");
  const TabletSet tablets = read_initial_csv(dir + "/initial.csv");
  prepared.model = compile_model(scene, tablets.radius, dt);
  prepared.state = make_state(tablets);
  prepared.timestep = resolve_time_step(scene, tablets.radius, 0.0);
  prepared.timestep.dt = dt;
  return payload;
}

namespace {

// An output interval under half the step acts every step (rounded up to one step): said, not
// silent (1e-9 s wrote a 62 MB trajectory of 0.3 s, or a checkpoint with fsync every step).
void warn_of_intervals_below_the_step(const Model& model, const std::vector<RunObserver*>& list) {
  for (const RunObserver* ob : list) {
    const double iv = ob->interval();
    if (!(iv > 0 && iv < 0.5 * model.dt)) continue;
    const std::string name = ob->name();
    const char* key = name == "trajectory" ? "output.trajectory_interval"
                      : name == "analysis" ? "output.sample_interval"
                      : name == "frames"   ? "output.frame_interval"
                                           : "output.checkpoint_interval";
    std::fprintf(stderr,
                 "drumsim: warning: %s = %.3g s is shorter than half the time step (%.3g s): "
                 "the %s output acts on every step\n",
                 key, iv, model.dt, name.c_str());
  }
}

// Whether `name` is one of drumsim render's default outputs: the directory render_<camera> of
// --all, or the file render_<camera>_<colours>_t<T>.png ("%.2f" seconds).
bool is_render_output(const std::string& name, bool is_directory) {
  for (const char* camera : {"end", "oblique", "nozzle"}) {
    const std::string stem = std::string("render_") + camera;
    if (name == stem) return is_directory;
    if (is_directory || name.rfind(stem + "_", 0) != 0) continue;
    for (const char* colours : {"uniform", "id", "alpha", "coating", "speed"}) {
      const std::string head = stem + "_" + colours + "_t";
      if (name.rfind(head, 0) != 0 || name.size() < head.size() + 5 ||
          name.compare(name.size() - 4, 4, ".png") != 0)
        continue;
      const std::string t = name.substr(head.size(), name.size() - head.size() - 4);
      const std::size_t dot = t.find_first_not_of("0123456789");  // digits, '.', two digits
      if (dot != std::string::npos && dot > 0 && t[dot] == '.' && t.size() == dot + 3 &&
          t.find_first_not_of("0123456789", dot + 1) == std::string::npos)
        return true;
    }
  }
  return false;
}

// A new run into the directory of an earlier one (it has scene.resolved.toml): the earlier
// run's outputs go first, or those this run does not write (a trajectory it turns off, frames,
// a checkpoint) would stay beside its own and describe another run; so do analyze's and
// render's by their default names. Other files are kept.
void remove_earlier_outputs(const std::string& dir, bool keep_deck) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(dir + "/scene.resolved.toml", ec)) return;
  for (const char* f : {"summary.json", "checkpoint.bin", "trajectory.csv", "tablets.csv",
                        "initial_contacts.csv",
                        "cov.csv", "repose.csv", "alpha_trace.csv", "frame_alpha.csv",
                        "timing.json", "final.png", "frames.mp4"}) {
    fs::remove(dir + "/" + f, ec);  // (not f.tmp: this run's own are open by now)
  }
  fs::remove_all(dir + "/frames", ec);
  // What `drumsim analyze` and `drumsim render` made of the earlier run, by their default names
  // only (analysis/ holding a summary.json, render_<camera>/, render_<camera>_<colours>_t<time>
  // .png): they describe it. A user's render_notes.md or analysis/ of notes stays.
  if (fs::exists(dir + "/analysis/summary.json", ec)) fs::remove_all(dir + "/analysis", ec);
  std::vector<fs::path> renders;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (is_render_output(it->path().filename().string(), it->is_directory(ec)))
      renders.push_back(it->path());
  for (const fs::path& p : renders) fs::remove_all(p, ec);
  // An exported or run deck (a DEM run left it); LIGGGHTS' own init has just replaced it.
  if (!keep_deck) fs::remove_all(dir + "/liggghts", ec);
}

}  // namespace

void check_job_options(const JobOptions& o) {
  // Before any settling: an unknown backend, or LIGGGHTS without its program, was found only
  // when the backend was made, after the bed had settled.
  if (std::string why = backend_unavailable(o.backend);
      !why.empty() && !(o.backend == "liggghts" && o.export_only)) {
    const std::vector<std::string> names = backend_names();
    if (std::find(names.begin(), names.end(), o.backend) == names.end()) {
      why += " (its backends:";
      for (const std::string& b : names) why += " " + b;
      why += ")";
    }
    throw InputError("--backend " + o.backend + ": " + why);
  }
  if (o.backend != "liggghts" && (o.export_only || o.procs != 1 || o.keep_dumps))
    throw InputError("--procs, --export-only and --keep-dumps are for --backend liggghts");
}

nlohmann::json run_job(const Scene& scene, const Prepared& prepared, const JobOptions& o,
                       const std::vector<std::uint8_t>* resume) {
  check_job_options(o);
  UndoNewDirectory undo(o.out_dir);
  const std::string dir = o.out_dir;
  Model model = prepared.model;
  State state = prepared.state;
  // The scene and the packing, once the setup below has accepted them: a resume needs them, and
  // they document a run that fails while rotating.
  std::uint64_t packing = 0;  // initial.csv's fingerprint, once written
  auto write_scene_and_packing = [&] {
    undo.disarm();
    if (resume) return;
    if (!undo.created()) remove_earlier_outputs(dir, o.backend == "liggghts");
    write_file_atomic(dir + "/scene.resolved.toml", scene_to_toml(scene));
    write_initial_csv(dir + "/initial.csv", prepared.state, prepared.model);
    if (!prepared.contacts.empty())  // (tablets.initial_contacts restarts with them)
      write_contacts_csv(dir + "/initial_contacts.csv", prepared.contacts, prepared.state.id);
    packing = file_fingerprint(dir + "/initial.csv");
  };

  // Observers before the backend: LIGGGHTS dumps exactly where they will sample.
  ObserverSet observers = make_observers(scene, model, dir, o, resume != nullptr);
  std::vector<RunObserver*> list = observers.list();
  BackendOptions bopt;
  bopt.threads = o.threads;
  bopt.bullet = scene.bullet;
  if (o.backend == "liggghts") bopt.liggghts = liggghts_options(scene, model, o, list);
  auto backend = make_backend(o.backend, bopt);
  // Before init(): LIGGGHTS writes its deck and starts there, and a refused run must not.
  bool checkpointable = backend->can_checkpoint();
  std::string blocker = checkpointable ? "" : "the " + std::string(backend->name()) + " backend";
  for (RunObserver* ob : list)
    if (!ob->can_checkpoint() && blocker.empty()) {
      checkpointable = false;
      blocker = std::string("the ") + ob->name() + " output";
    }
  if (!o.export_only && scene.output.checkpoint_interval > 0 && !checkpointable)
    throw InputError(where_given(scene, {"output.checkpoint_interval"}) +
                     "key 'output.checkpoint_interval': " + blocker + " cannot be checkpointed");
  backend->init(model, state);
  if (!resume) backend->set_contact_history(prepared.contacts);  // the settled bed's springs

  // Export only: the deck is written; record where and stop before rotating.
  if (o.export_only) {
    write_scene_and_packing();
    nlohmann::json summary;
    summary["scene"] = scene.name;
    summary["backend"] = std::string(backend->name());
    summary["drumsim_version"] = version();
    summary["exported_only"] = true;
    summary["liggghts_dir"] = "liggghts";  // in the run directory, as liggghts_dumps
    summary["n_tablets"] = model.n;
    summary["dt_s"] = model.dt;
    summary["steps"] = bopt.liggghts.total_steps;
    summary["frame_every_steps"] = bopt.liggghts.frame_every;
    summary["liggghts_dumps"] = "liggghts/post/dump.<step>.liggghts";  // t = step * dt_s
    summary["liggghts_id_offset"] = liggghts::kIdOffset;  // LIGGGHTS atom id = tablet id + this
    write_file_atomic(dir + "/summary.json", summary.dump(2) + "\n");
    return summary;
  }

  CheckpointObserver checkpoint(dir + "/checkpoint.bin", scene.output.checkpoint_interval,
                                scene_identity(scene), *backend, list, scene.name,
                                prepared.settle);
  if (checkpointable) list.push_back(&checkpoint);
  warn_of_intervals_below_the_step(model, list);

  // Resume: restore state, backend and observers from the checkpoint, in the order saved.
  if (resume) {
    BlobReader r(resume->data(), resume->size(), dir + "/checkpoint.bin");
    r.get<std::uint64_t>();
    if (r.get_string() != backend->name())
      throw InputError(dir + "/checkpoint.bin: written by another backend");
    r.get<double>();
    std::string name;
    SettleReport settle;
    get_run_record(r, name, settle, checkpoint.packing_);
    load_state(r, state);
    if (state.n != model.n) throw InputError(dir + "/checkpoint.bin: tablet count differs");
    backend->init(model, state);
    backend->load(model, r);
    const auto count = r.get<std::uint32_t>();
    if (count != observers.list().size())
      throw InputError(dir + "/checkpoint.bin: outputs differ from the scene's");
    for (RunObserver* ob : observers.list()) {
      if (r.get_string() != ob->name())
        throw InputError(dir + "/checkpoint.bin: outputs differ from the scene's");
      ob->load(r);
    }
    if (!r.at_end()) throw InputError(dir + "/checkpoint.bin: trailing data");
  }
  write_scene_and_packing();
  if (!resume) checkpoint.packing_ = packing;

  RunOptions ropt;
  ropt.progress = o.progress && !o.quiet;
  ropt.label = std::string(backend->name());
  ropt.stop = o.stop;
  const RunStats stats =
      run_rotation(model, state, *backend, scene.simulation.duration, list, ropt);

  if (stats.interrupted) {
    // A checkpoint keeps the partial outputs for the resume; without one they are dropped.
    if (checkpointable) {
      checkpoint.write(model, state);
      for (RunObserver* ob : observers.list()) ob->suspend();
    }
    nlohmann::json partial;
    partial["interrupted"] = true;
    partial["checkpoint"] = checkpointable;
    partial["time_s"] = state.time;
    return partial;
  }

  nlohmann::json summary;
  summary["scene"] = scene.name;
  summary["backend"] = std::string(backend->name());
  summary["drumsim_version"] = version();
  summary["n_tablets"] = model.n;
  summary["dt_s"] = model.dt;
  summary["dt_auto"] = prepared.timestep.automatic;
  summary["dt_over_rayleigh"] = model.dt / prepared.timestep.rayleigh;
  summary["dt_over_contact_time"] = model.dt / prepared.timestep.contact_time;
  // The whole rotation, also when resumed (rotation starts at step 0); the wall time and speed
  // are this process's stepping.
  summary["steps"] = state.step;
  summary["simulated_s"] = static_cast<double>(state.step) * model.dt;
  if (resume) summary["resumed_at_s"] = static_cast<double>(state.step - stats.steps) * model.dt;
  summary["wall_s"] = stats.wall_s;
  summary["particle_steps_per_s"] = stats.particle_steps_per_s;  // the backend's own steps
  if (backend->own_steps() >= 0 && stats.own_steps > 0) {  // Bullet: its own steps, not dt_s's
    summary["backend_steps"] = stats.own_steps;
    summary["backend_dt_s"] = stats.simulated_s / static_cast<double>(stats.own_steps);
  }
  summary["threads"] = o.threads;
  if (o.backend == "liggghts") {
    summary["procs"] = o.procs;
    summary["liggghts_dir"] = "liggghts";
  }
  summary["interrupted"] = stats.interrupted;
  summary["settled"] = prepared.settle.performed;
  summary["settle_time_s"] = prepared.settle.time;
  // (null without a settling: "false" read as "not at rest")
  summary["settle_at_rest"] =
      prepared.settle.performed ? nlohmann::json(prepared.settle.at_rest) : nlohmann::json();
  summary["settle_wall_s"] = prepared.settle.wall_s;
  summary["settled_fill_fraction"] =
      prepared.settle.performed ? prepared.settle.fill_fraction : bed_fill_fraction(model, prepared.state);
  summary["max_overlap_ratio"] = std::max(backend->max_overlap_ratio(), 0.0);
  summary["rpm"] = scene.drum.rpm;
  summary["tablet_diameter_m"] = scene.tablets.diameter;
  summary["seed"] = scene.simulation.seed;
  summary["resumed"] = resume != nullptr;
  observers.finish(model, state, dir, summary);
  checkpoint.on_finish(model, state, dir, summary);
  summary["state_hash"] = state_hash(state);
  write_file_atomic(dir + "/summary.json", summary.dump(2) + "\n");
  return summary;
}

namespace {
// A summary's number, or NaN when the key is absent or null.
double summary_number(const nlohmann::json& s, const char* key) {
  const auto it = s.find(key);
  return it != s.end() && it->is_number() ? it->get<double>() : NAN;
}
}  // namespace

void print_results(const nlohmann::json& s) {
  const auto number = [&s](const char* key) { return summary_number(s, key); };
  if (!s.contains("analysis_samples") || !s.contains("surface_time_mean_s")) return;
  const auto g = [](double v, const char* unit) {
    if (!std::isfinite(v)) return std::string("n/a");
    char text[48];
    std::snprintf(text, sizeof text, "%.3g%s", v, unit);
    return std::string(text);
  };
  std::fprintf(stderr,
               "drumsim: results over %s from t = %s (%.0f tablets; docs/analysis.md):\n"
               "  surface time T_s      %s per tablet (mean), sigma %s over tablets, CoV %s\n"
               "  never sprayed         %s of the tablets\n"
               "  circulation time T_c  %s (mean over the %.0f tablets with 2+ passes)\n",
               g(number("analysis_window_s"), " s").c_str(),
               g(number("analysis_start_s"), " s").c_str(), number("n_tablets"),
               g(number("surface_time_mean_s"), " s").c_str(),
               g(number("surface_time_std_s"), " s").c_str(), g(number("cov"), "").c_str(),
               g(100 * number("fraction_never_sprayed"), " %").c_str(),
               g(number("circulation_time_mean_s"), " s").c_str(),
               number("tablets_with_2plus_events"));
  const bool steady = s.value("steady", false);
  std::fprintf(stderr, "  repose angle          %s (%s)\n",
               g(number("repose_angle_deg"), " deg").c_str(),
               steady ? ("steady from " + g(number("steady_after_s"), " s")).c_str()
                      : "not steady by the test: the last quarter's mean");
  const double b = number("cov_exponent"), reached = number("cov_10pct_reached_s");
  const double at = number("time_to_cov_10pct_s");
  const double far = number("time_to_cov_10pct_extrapolated_s");
  std::string when;
  if (std::isfinite(reached)) {
    when = "reached 10 % after " + g(reached, " s");
  } else if (std::isfinite(at)) {
    when = "10 % after " + g(at, " s") + " by the fit";
  } else if (std::isfinite(far)) {
    when = "10 % only after " + g(far, " s") + " by the fit, " +
           g(far / number("analysis_window_s"), "") + " times this run: an extrapolation";
  } else {
    const auto why = s.find("time_to_cov_null_reason");  // a string, or null
    when = "no time to 10 %: " +
           (why != s.end() && why->is_string() ? why->get<std::string>() : std::string("no fit"));
  }
  std::fprintf(stderr, "  CoV over time         ~ tau^%s (fit r^2 %s); %s\n", g(b, "").c_str(),
               g(number("cov_fit_r2"), "").c_str(), when.c_str());
}

// A run whose statistics are empty says why on stderr (even with --quiet): no sample had a
// zone (the free-surface fit found no bed), or the zone never caught a tablet.
void warn_if_nothing_sprayed(const nlohmann::json& s) {
  const auto number = [&s](const char* key) { return summary_number(s, key); };
  const double samples = number("analysis_samples");
  if (samples > 0 && number("samples_without_zone") == samples) {
    std::fprintf(stderr,
                 "drumsim: warning: no spray zone in any of the %.0f samples: the free-surface "
                 "fit found no bed (too few tablets?); the surface-time statistics are empty\n",
                 samples);
  } else if (number("fraction_never_sprayed") == 1.0) {
    std::fprintf(stderr,
                 "drumsim: warning: no tablet was ever sprayed in the analysed %.2g s: the "
                 "zone may miss the bed (spray.center, spray.direction) or the run is too "
                 "short\n",
                 number("analysis_window_s"));
  }
}


}  // namespace drumsim
