#include "sweep/study.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <toml++/toml.h>

#include "backends/backend.h"
#include "cli/job.h"
#include "core/error.h"
#include "core/model.h"
#include "core/timestep.h"
#include "io/checkpoint.h"
#include "io/scene_io.h"
#include "io/set_value.h"
#include "sim/fill.h"
#include "sim/prepare.h"

namespace drumsim {
namespace {

namespace fs = std::filesystem;

// A TOML value as the text `--set key=value` takes; empty for tables and dates.
std::string value_text(const toml::node& n) {
  if (const auto* v = n.as_integer()) return std::to_string(v->get());
  if (const auto* v = n.as_floating_point()) return format_toml_double(v->get());
  if (const auto* v = n.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = n.as_string()) return toml_quote(v->get());
  if (const auto* a = n.as_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string e = value_text(*a->get(i));
      if (e.empty()) return "";
      s += (i ? ", " : "") + e;
    }
    return s + "]";
  }
  return "";
}

// Strips the "command line (--set k): " prefix the scene parser puts on override errors.
std::string bare_message(const std::string& msg) {
  const std::string prefix = "command line (--set ";
  if (msg.rfind(prefix, 0) == 0) {
    const auto end = msg.find("): ");
    if (end != std::string::npos) return msg.substr(end + 3);
  }
  return msg;
}

// ---------------------------------------------------------------------------------------------
// Reader over the study tree: typed getters that record which keys were used, and errors that
// name file:line and the full key.
class StudyReader {
 public:
  explicit StudyReader(std::string origin) : origin_(std::move(origin)) {}

  std::string where(const toml::node* n) const {
    if (n && n->source().begin.line > 0) return origin_ + ":" + std::to_string(n->source().begin.line);
    return n ? "command line (--set)" : origin_;
  }
  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& msg) const {
    throw InputError(where(n) + ": key '" + key + "': " + msg);
  }

  // Marks `key` of table `t` (named `path`) as known; returns it or null.
  const toml::node* get(const toml::table& t, const std::string& path, const char* key) {
    known_[path].insert(key);
    return t.get(key);
  }
  const toml::table* table(const toml::table& t, const std::string& path, const char* key) {
    const toml::node* n = get(t, path, key);
    if (n && !n->is_table()) fail(n, join(path, key), "expected a table");
    return n ? n->as_table() : nullptr;
  }
  std::string string(const toml::table& t, const std::string& path, const char* key,
                     const std::string& fallback) {
    const toml::node* n = get(t, path, key);
    if (!n) return fallback;
    if (!n->is_string()) fail(n, join(path, key), "expected a string");
    return *n->value<std::string>();
  }
  std::vector<std::string> strings(const toml::table& t, const std::string& path, const char* key,
                                   bool required) {
    const toml::node* n = get(t, path, key);
    std::vector<std::string> out;
    if (!n) {
      if (required) fail(&t, join(path, key), "missing");
      return out;
    }
    const toml::array* a = n->as_array();
    if (!a) fail(n, join(path, key), "expected an array of strings");
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(n, join(path, key), "expected an array of strings");
      out.push_back(*e.value<std::string>());
    }
    return out;
  }

  // Every table key not marked known is an error, with a suggestion.
  void check_unknown(const toml::table& t, const std::string& path) const {
    const auto here = known_.find(path);
    if (here == known_.end()) return;
    for (auto&& [k, node] : t) {
      const std::string name(k.str());
      if (here->second.count(name)) continue;
      std::string hint;
      std::size_t best = 3;
      for (const auto& cand : here->second)
        if (const std::size_t d = edit_distance(name, cand); d < best) {
          best = d;
          hint = " (did you mean '" + join(path, cand.c_str()) + "'?)";
        }
      fail(&node, join(path, name.c_str()), "unknown key" + hint);
    }
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string origin_;
  std::map<std::string, std::set<std::string>> known_;
};

// Flattens a table of scene settings into key=value pairs ("tablets.diameter" and
// [set.tablets] diameter = ... are the same key).
void flatten(const StudyReader& r, const toml::table& t, const std::string& prefix,
             const std::string& path, std::vector<StudySetting>& out) {
  for (auto&& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = node.as_table()) {
      flatten(r, *sub, key, path, out);
      continue;
    }
    const std::string value = value_text(node);
    if (value.empty()) r.fail(&node, path + "." + key, "expected a scene value");
    // "drum.length" = 0.02 and drum.length = 0.03 (or [set.drum]) in one table: the first won.
    for (const StudySetting& x : out)
      if (x.key == key && x.where.rfind("command line", 0) != 0)
        r.fail(&node, path + "." + key, "given twice (also at " + x.where + ")");
    out.push_back({key, value, r.where(&node)});
  }
}

// Applies `--set study.key=value` to the [study] table of the tree.
void apply_study_override(toml::table& root, const std::string& key, const std::string& value) {
  const std::string sub = key.substr(std::string("study.").size());
  if (sub.empty() || sub.find('.') != std::string::npos)
    throw InputError("command line (--set " + key + "): expected study.<key>=value");
  if (!root.get("study")) root.insert("study", toml::table{});
  toml::table* t = root.get("study")->as_table();
  if (!t) throw InputError("command line (--set " + key + "): [study] is not a table");
  toml::table parsed = parse_set_value(key, value);
  parsed.get("v")->visit([&](auto& x) { t->insert_or_assign(sub, x); });
}


// A fill given as a fraction becomes its tablet count, so that "fill 0.30" and "911 tablets"
// are the same scene. Errors name keys, and where they were given (where_given).
void make_count_explicit(Scene& s) {
  // An initial CSV is read when the run starts: a missing one is a study error now, not a
  // failed run later.
  std::error_code ec;
  for (const auto& [key, file] : initial_files(s))
    if (!file->empty() && (!std::filesystem::is_regular_file(*file, ec) || !std::ifstream(*file)))
      throw InputError(where_given(s, {key}) + std::string(key) + " = \"" + *file +
                       "\": cannot open (missing, unreadable or not a file)");
  if (!s.tablets.initial.empty() || s.tablets.count > 0) return;
  const std::int64_t n = tablets_for_fill(s);
  if (n < 1)
    throw InputError(where_given(s, {"tablets.fill"}) +
                     "the fill gives no tablets; raise tablets.fill");
  if (n > kMaxTablets)
    throw InputError(where_given(s, {"tablets.fill"}) + "the fill gives " + std::to_string(n) +
                     " tablets, more than " + std::to_string(kMaxTablets) +
                     "; lower tablets.fill");
  s.tablets.count = static_cast<int>(n);
  s.tablets.fill = TabletsDef{}.fill;
}

bool same_value(const std::string& a, const std::string& b) {
  char* ea = nullptr;
  char* eb = nullptr;
  const double x = std::strtod(a.c_str(), &ea), y = std::strtod(b.c_str(), &eb);
  if (!a.empty() && !b.empty() && *ea == 0 && *eb == 0) return x == y;
  return a == b;
}

// "rpm50", "diameter0.004": the key's last part and the value, numbers in shortest form.
std::string id_part(const std::string& key, const std::string& value) {
  std::string s = key.substr(key.rfind('.') + 1);
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  std::string text = value;
  if (!value.empty() && *end == 0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    text = buf;
  }
  for (char c : text) {
    if (c == '"') continue;
    s += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  }
  return s;
}

}  // namespace

const std::vector<std::string>& known_backends() {
  static const std::vector<std::string> names = {"dem", "bullet", "liggghts"};
  return names;
}

std::string factor_value(const Scene& scene, const std::string& key) {
  if (key == "tablets.fill" && scene.tablets.count > 0 && scene.drum.enabled) {
    const double v_drum = std::numbers::pi * 0.25 * scene.drum.diameter * scene.drum.diameter *
                          scene.drum.length;
    const double d = scene.tablets.diameter;
    const double v_tablet = std::numbers::pi * d * d * d / 6.0;
    const double fill = scene.tablets.count * v_tablet / (v_drum * scene.tablets.packing_fraction);
    return format_toml_double(std::round(fill * 1e3) / 1e3);  // nominal: 3 decimals
  }
  const toml::table t = toml::parse(scene_to_toml(scene));
  const toml::node* n = t.at_path(key).node();
  return n ? value_text(*n) : "";
}

Study load_study(const std::string& path, const std::vector<std::string>& sets,
                 const std::vector<std::string>& backends) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": study file not found");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, not a study file");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(path + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": TOML syntax error: " +
                     std::string(e.description()));
  }

  // Command-line settings: study.* into the tree, the rest are scene keys for every case.
  Study st;
  std::vector<StudySetting> cli_sets;
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--set " + s + ": expected key.path=value");
    const std::string key = s.substr(0, eq), value = s.substr(eq + 1);
    if (key.rfind("study.", 0) == 0)
      apply_study_override(root, key, value);
    else
      cli_sets.push_back({key, value, "command line (--set " + key + ")"});
  }

  // [study]
  StudyReader r(path);
  st.path = path;
  st.name = fs::path(path).stem().string();
  const toml::table* meta = r.table(root, "", "study");
  if (!meta) throw InputError(path + ": missing the [study] table (scene, backends, seeds)");
  st.title = r.string(*meta, "study", "title", st.name);
  const std::string scene_rel = r.string(*meta, "study", "scene", "");
  if (scene_rel.empty()) r.fail(meta, "study.scene", "missing: the base scene file");
  st.base_scene = fs::path(scene_rel).is_relative()
                      ? (fs::path(path).parent_path() / scene_rel).lexically_normal().string()
                      : scene_rel;
  st.backends = r.strings(*meta, "study", "backends", false);
  const toml::node* backends_node = meta->get("backends");
  if (backends_node && st.backends.empty())
    r.fail(backends_node, "study.backends", "expected a non-empty array of backend names");
  if (st.backends.empty()) st.backends = {"dem"};
  for (std::size_t k = 0; k < st.backends.size(); ++k)
    if (std::find(st.backends.begin(), st.backends.begin() + k, st.backends[k]) !=
        st.backends.begin() + k)
      r.fail(backends_node, "study.backends", "backend '" + st.backends[k] + "' given twice");
  for (const std::string& b : st.backends)
    if (std::find(known_backends().begin(), known_backends().end(), b) == known_backends().end())
      r.fail(backends_node, "study.backends",
             "unknown backend '" + b + "' (known: dem, bullet, liggghts)");
  // --backend picks some of the study's backends (it used to replace them, running ones the
  // study does not have).
  const std::vector<std::string> study_backends = st.backends;
  std::string listed;
  for (const std::string& b : study_backends) listed += (listed.empty() ? "" : ", ") + b;
  for (std::size_t k = 0; k < backends.size(); ++k) {
    const std::string& b = backends[k];
    if (std::find(study_backends.begin(), study_backends.end(), b) == study_backends.end())
      throw InputError("--backend " + b + ": not one of the study's backends (" + listed +
                       "); add it to study.backends, or --set study.backends=[...]");
    if (std::find(backends.begin(), backends.begin() + k, b) != backends.begin() + k)
      throw InputError("--backend " + b + " given twice");  // (two runs in one directory)
  }
  if (!backends.empty()) st.backends = backends;
  if (const toml::node* n = r.get(*meta, "study", "seeds")) {
    const toml::array* a = n->as_array();
    if (!a || a->empty()) r.fail(n, "study.seeds", "expected a non-empty array of integers >= 0");
    for (const toml::node& e : *a) {
      if (!e.is_integer() || *e.value<std::int64_t>() < 0)
        r.fail(n, "study.seeds", "expected a non-empty array of integers >= 0");
      const auto seed = static_cast<std::uint64_t>(*e.value<std::int64_t>());
      if (std::find(st.seeds.begin(), st.seeds.end(), seed) != st.seeds.end())
        r.fail(n, "study.seeds", "seed " + std::to_string(seed) + " given twice (the runs would be "
                                 "the same, in the same directory)");
      st.seeds.push_back(seed);
    }
  } else {
    st.seeds = {1};
  }
  r.check_unknown(*meta, "study");

  // The base scene must read on its own; its errors name its own file and line.
  load_scene(st.base_scene);

  // [set]: scene keys for every case.
  if (const toml::table* set = r.table(root, "", "set")) flatten(r, *set, "", "set", st.set);
  st.set.insert(st.set.end(), cli_sets.begin(), cli_sets.end());

  // [[series]]
  r.get(root, "", "series");
  const toml::node* series_node = root.get("series");
  const toml::array* series = series_node ? series_node->as_array() : nullptr;
  if (!series || series->empty() || !series->is_array_of_tables())
    r.fail(series_node, "series", "expected one or more [[series]] tables");
  std::set<std::string> varied;
  for (std::size_t k = 0; k < series->size(); ++k) {
    const toml::table& t = *series->get(k)->as_table();
    const std::string p = "series[" + std::to_string(k) + "]";
    StudySeries s;
    s.where = r.where(&t);
    s.name = r.string(t, p, "name", "");
    if (s.name.empty()) r.fail(&t, p + ".name", "missing: every series needs a name");
    // The name is a directory of the sweep's output: letters, digits, '_', '-', '.' only.
    if (s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                 "0123456789_-.") != std::string::npos ||
        s.name == "." || s.name == "..")
      r.fail(t.get("name"), p + ".name",
             "'" + s.name + "': use letters, digits, '_', '-' and '.' (it names a directory)");
    for (const StudySeries& other : st.series)
      if (other.name == s.name) r.fail(t.get("name"), p + ".name", "duplicate series name '" + s.name + "'");
    s.title = r.string(t, p, "title", s.name);
    s.backends = r.strings(t, p, "backends", false);
    if (t.get("backends") && s.backends.empty())
      r.fail(t.get("backends"), p + ".backends", "expected a non-empty array of backend names");
    for (const std::string& b : s.backends) {
      if (std::find(known_backends().begin(), known_backends().end(), b) == known_backends().end())
        r.fail(t.get("backends"), p + ".backends", "unknown backend '" + b + "'");
      // (such a series ran nothing: "no runs left on this machine")
      if (std::find(study_backends.begin(), study_backends.end(), b) == study_backends.end())
        r.fail(t.get("backends"), p + ".backends",
               "backend '" + b + "' is not one of study.backends (" + listed + ")");
    }
    if (const toml::table* set = r.table(t, p, "set")) flatten(r, *set, "", p + ".set", s.set);

    const toml::node* vn = r.get(t, p, "vary");
    const toml::array* vary = vn ? vn->as_array() : nullptr;
    if (!vary || vary->empty() || vary->size() > 2 || !vary->is_array_of_tables())
      r.fail(vn ? vn : &t, p + ".vary",
             "expected one or two [[series.vary]] tables (the x axis, then the curves)");
    for (std::size_t a = 0; a < vary->size(); ++a) {
      const toml::table& at = *vary->get(a)->as_table();
      const std::string ap = p + ".vary[" + std::to_string(a) + "]";
      StudyAxis axis;
      axis.where = r.where(&at);
      axis.key = r.string(at, ap, "key", "");
      if (axis.key.empty()) r.fail(&at, ap + ".key", "missing: the scene key to vary");
      axis.key_where = r.where(at.get("key"));
      const toml::node* values = r.get(at, ap, "values");
      const toml::array* va = values ? values->as_array() : nullptr;
      if (!va || va->empty()) r.fail(values ? values : &at, ap + ".values", "expected a non-empty array");
      axis.where = r.where(values);  // value errors point at the values
      for (const toml::node& e : *va) {
        const std::string v = value_text(e);
        if (v.empty()) r.fail(values, ap + ".values", "expected scene values");
        // (the runs merged into one point, and the trends compared it with itself)
        if (std::find(axis.values.begin(), axis.values.end(), v) != axis.values.end())
          r.fail(&e, ap + ".values", "value " + v + " given twice");
        axis.values.push_back(v);
      }
      axis.labels = r.strings(at, ap, "labels", false);
      if (!axis.labels.empty() && axis.labels.size() != axis.values.size())
        r.fail(at.get("labels"), ap + ".labels", "expected one label per value");
      r.check_unknown(at, ap);
      for (const StudyAxis& other : s.vary)
        if (other.key == axis.key) r.fail(&at, ap + ".key", "'" + axis.key + "' is varied twice");
      // (the varied values silently won over the series' own setting)
      for (const StudySetting& x : s.set)
        if (x.key == axis.key)
          r.fail(&at, ap + ".key", "'" + axis.key + "' is varied and also set by the series (" +
                                       x.where + ")");
      varied.insert(axis.key);
      s.vary.push_back(std::move(axis));
    }
    r.check_unknown(t, p);
    st.series.push_back(std::move(s));
  }

  // [plots]
  std::vector<std::pair<std::string, std::string>> trace;
  const toml::node* trace_node = nullptr;
  if (const toml::table* plots = r.table(root, "", "plots")) {
    if (const toml::table* tt = r.table(*plots, "plots", "trace")) {
      std::vector<StudySetting> kv;
      flatten(r, *tt, "", "plots.trace", kv);
      for (const auto& s : kv) trace.emplace_back(s.key, s.value);
      trace_node = tt;
    }
    r.check_unknown(*plots, "plots");
  }
  r.check_unknown(root, "");

  // Each setting on its own over the base scene, so that an error names its own line.
  for (const StudySeries& s : st.series) {
    struct Check {
      StudySetting setting;
      std::string key_where;  // where an unknown key is named
    };
    std::vector<Check> all;
    for (const StudySetting& x : s.set) all.push_back({x, x.where});
    for (const StudyAxis& a : s.vary)
      for (const std::string& v : a.values) all.push_back({{a.key, v, a.where}, a.key_where});
    for (const Check& one : all) try {
        load_scene(st.base_scene, {one.setting.key + "=" + one.setting.value});
      } catch (const InputError& e) {
        const std::string message = bare_message(e.what());
        const bool key = message.find("unknown key") != std::string::npos;
        throw InputError((key ? one.key_where : one.setting.where) + ": series '" + s.name +
                         "': " + message);
      }
  }
  for (const StudySetting& one : st.set) {
    if (varied.count(one.key))
      throw InputError(one.where + ": key '" + one.key +
                       "': a series varies this key; it cannot be set for the whole study");
    try {
      load_scene(st.base_scene, {one.key + "=" + one.value});
    } catch (const InputError& e) {
      if (one.where.rfind("command line", 0) == 0) throw;
      throw InputError(one.where + ": " + bare_message(e.what()));
    }
  }

  // Factor keys: everything a series sets or varies, in study order.
  auto add_factor = [&](const std::string& key) {
    if (std::find(st.factor_keys.begin(), st.factor_keys.end(), key) == st.factor_keys.end())
      st.factor_keys.push_back(key);
  };
  for (const StudySeries& s : st.series) {
    for (const StudyAxis& a : s.vary) add_factor(a.key);
    for (const StudySetting& x : s.set) add_factor(x.key);
  }

  // Points: the cross product of each series' axes; equal scenes merge.
  std::map<std::uint64_t, int> by_scene;
  for (const StudySeries& s : st.series) {
    const std::size_t n0 = s.vary[0].values.size();
    const std::size_t n1 = s.vary.size() > 1 ? s.vary[1].values.size() : 1;
    for (std::size_t i = 0; i < n0; ++i)
      for (std::size_t j = 0; j < n1; ++j) {
        std::vector<std::string> overrides;
        std::string desc = "series '" + s.name + "' (";
        for (const StudySetting& x : st.set)
          if (x.where.rfind("command line", 0) != 0) overrides.push_back(x.key + "=" + x.value);
        for (const StudySetting& x : s.set) overrides.push_back(x.key + "=" + x.value);
        for (std::size_t a = 0; a < s.vary.size(); ++a) {
          const std::string& v = s.vary[a].values[a == 0 ? i : j];
          overrides.push_back(s.vary[a].key + "=" + v);
          desc += (a ? ", " : "") + s.vary[a].key + " = " + v;
        }
        desc += ")";
        for (const StudySetting& x : st.set)
          if (x.where.rfind("command line", 0) == 0) overrides.push_back(x.key + "=" + x.value);
        Scene scene;
        try {
          scene = load_scene(st.base_scene, overrides);
          make_count_explicit(scene);
          resolve_time_step(scene, {}, 0.0);
          // The fill's own refusal ("do not fit") and what the series' backends refuse in its
          // model (Bullet's step, LIGGGHTS' laws, checkpoints), for every seed: now, not as
          // failed runs after --list had shown them (a few ms per point). Backends missing
          // here are skipped by the sweep, so not checked.
          if (scene.tablets.initial.empty() && scene.tablets.count <= kMaxTablets)
            for (std::uint64_t seed : st.seeds) {
              const TabletSet t =
                  make_random_fill(scene, static_cast<int>(scene.tablets.count), seed);
              const Model m =
                  compile_model(scene, t.radius, resolve_time_step(scene, t.radius, 0.0).dt);
              for (const std::string& b : s.backends.empty() ? st.backends : s.backends)
                if (backend_unavailable(b).empty()) check_backend_settings(scene, m, b);
            }
        } catch (const InputError& e) {
          throw InputError(s.where + ": " + desc + ": " + bare_message(e.what()));
        }
        const std::uint64_t fp = scene_identity(scene);
        auto [it, fresh] = by_scene.emplace(fp, static_cast<int>(st.points.size()));
        if (fresh) {
          StudyPoint p;
          p.scene = scene;
          p.where = s.where + ": " + desc;
          st.points.push_back(std::move(p));
        }
        StudyPoint& p = st.points[it->second];
        if (std::find(p.series.begin(), p.series.end(), s.name) == p.series.end())
          p.series.push_back(s.name);
        for (const std::string& b : s.backends.empty() ? st.backends : s.backends)
          if (std::find(st.backends.begin(), st.backends.end(), b) != st.backends.end() &&
              std::find(p.backends.begin(), p.backends.end(), b) == p.backends.end())
            p.backends.push_back(b);
      }
  }

  // Factor values and ids: the keys whose value differs between points name them.
  for (StudyPoint& p : st.points)
    for (const std::string& key : st.factor_keys) p.factors[key] = factor_value(p.scene, key);
  // A fill names a point only when the count does not (the paper's study varies the count, and
  // its fills follow; a study that varies only the fill got the same id for every fill).
  std::set<std::string> ids;
  auto differs = [&](const StudyPoint& p, const std::string& key) {
    bool d = false;
    for (const StudyPoint& q : st.points) d |= !same_value(q.factors.at(key), p.factors.at(key));
    return d;
  };
  const bool counts_differ =
      std::find(st.factor_keys.begin(), st.factor_keys.end(), "tablets.count") !=
          st.factor_keys.end() &&
      std::any_of(st.points.begin(), st.points.end(),
                  [&](const StudyPoint& p) { return differs(p, "tablets.count"); });
  for (StudyPoint& p : st.points) {
    for (const std::string& key : st.factor_keys) {
      if (key == "tablets.fill" && counts_differ) continue;
      if (differs(p, key) && !p.factors[key].empty())
        p.id += (p.id.empty() ? "" : "-") + id_part(key, p.factors[key]);
    }
    if (p.id.empty()) p.id = "base";
    if (!ids.insert(p.id).second) throw InputError(p.where + ": two different scenes get the id '" + p.id + "'");
    p.scene.name = p.id;
  }

  // Runs: point x backend x seed.
  for (int k = 0; k < static_cast<int>(st.points.size()); ++k) {
    const StudyPoint& p = st.points[k];
    // The step of the point's smallest tablet (the same for every backend and seed): a size
    // distribution's (truncated at -2 sigma) sets it (--list showed one size's steps for every
    // spread; walkthrough).
    const TabletsDef& tab = p.scene.tablets;
    double dt = 0;
    try {
      dt = resolve_time_step(p.scene, {0.5 * (tab.diameter - 2 * tab.diameter_std)}, 0.0).dt;
    } catch (const InputError& e) {  // (a user dt the smallest possible tablet cannot take)
      throw InputError(p.where + ": its smallest tablets (-2 sigma): " + e.what());
    }
    const double cost = static_cast<double>(tab.count) * std::round(p.scene.simulation.duration / dt);
    for (const std::string& b : p.backends)
      for (std::uint64_t seed : st.seeds) {
        StudyRun run;
        run.point = k;
        run.backend = b;
        run.seed = seed;
        run.scene = p.scene;
        run.scene.simulation.seed = seed;
        run.dir = "runs/" + p.id + "/" + b + "-seed" + std::to_string(seed);
        run.cost = cost;
        st.runs.push_back(std::move(run));
      }
  }

  // The Fig. 3 case: [plots] trace, else the base scene's own point, else the first.
  st.trace_point = -1;
  if (!trace.empty()) {
    for (int k = 0; k < static_cast<int>(st.points.size()) && st.trace_point < 0; ++k) {
      bool match = true;
      for (const auto& [key, value] : trace)
        match &= same_value(factor_value(st.points[k].scene, key), value);
      if (match) st.trace_point = k;
    }
    if (st.trace_point < 0) r.fail(trace_node, "plots.trace", "matches no case of the study");
  } else {
    std::vector<std::string> overrides;
    for (const StudySetting& x : st.set) overrides.push_back(x.key + "=" + x.value);
    Scene b = load_scene(st.base_scene, overrides);
    try {
      make_count_explicit(b);
    } catch (const InputError& e) {
      // The study's settings reach the scene as --set: name the base scene, not the command
      // line (the line of the key when the base scene writes it).
      const std::string m = bare_message(e.what());
      throw InputError(m.rfind(st.base_scene, 0) == 0 ? m : st.base_scene + ": " + m);
    }
    for (int k = 0; k < static_cast<int>(st.points.size()) && st.trace_point < 0; ++k)
      if (scene_identity(st.points[k].scene) == scene_identity(b)) st.trace_point = k;
    if (st.trace_point < 0) st.trace_point = 0;
  }
  return st;
}

}  // namespace drumsim
