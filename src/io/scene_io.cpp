#include "io/scene_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "core/drum_shape.h"
#include "core/error.h"
#include "io/scene_schema.h"
#include "io/set_value.h"

namespace drumsim {
namespace {

std::string join(const std::vector<std::string>& parts, const std::string& last) {
  std::string out;
  for (const auto& p : parts) out += p + ".";
  return out + last;
}

// v as a TOML array of three floats.
std::string toml_vec(const Vec3& v) {
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "[" + string&&.
  std::string out = "[";
  for (const double x : {v.x, v.y, v.z}) {
    if (out.size() > 1) out += ", ";
    out += format_toml_double(x);
  }
  return out + "]";
}

// The names a choice allows, quoted and comma-separated ("a", "b"): for its errors and its docs.
std::string quoted_list(std::initializer_list<const char*> names) {
  std::string out;
  for (const char* n : names) {
    if (!out.empty()) out += ", ";
    out += toml_quote(n);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Reader: takes values from a TOML tree, validates, records which keys were used.
class TomlReader final : public SchemaVisitor {
 public:
  TomlReader(const toml::table& root, std::string origin, std::set<std::string> overridden)
      : origin_(std::move(origin)), overridden_(std::move(overridden)) {
    stack_.push_back(&root);
  }

  void begin_table(const char* name, const char*) override {
    known_[join(path_, "")].insert(name);
    const toml::table* parent = stack_.back();
    const toml::node* node = parent ? parent->get(name) : nullptr;
    if (node && !node->is_table()) fail(node, name, "must be a table");
    path_.emplace_back(name);
    stack_.push_back(node ? node->as_table() : nullptr);
  }
  void end_table() override {
    path_.pop_back();
    stack_.pop_back();
  }

  void table_array(const char* name, const char*, Scene& s, std::size_t (*)(const Scene&),
                   void (*resize)(Scene&, std::size_t), ElementVisit visit) override {
    known_[join(path_, "")].insert(name);
    const toml::node* node = find(name);
    if (!node) return;
    const toml::array* arr = node->as_array();
    // (an empty array is none: `--set planes=[]` clears the file's planes)
    if (!arr || (!arr->empty() && !arr->is_array_of_tables()))
      fail(node, name, "must be an array of tables ([[" + std::string(name) + "]])");
    resize(s, arr->size());
    for (std::size_t k = 0; k < arr->size(); ++k) {
      path_.push_back(std::string(name) + "[" + std::to_string(k) + "]");
      stack_.push_back(arr->get(k)->as_table());
      visit(*this, s, k);
      stack_.pop_back();
      path_.pop_back();
    }
  }

  void number(const char* key, double& v, Range r, const char*, const char*) override {
    if (const toml::node* n = find(key)) v = read_number(n, key, r);
  }
  void integer(const char* key, int& v, Range r, const char*) override {
    const toml::node* n = find(key);
    if (!n) return;
    if (!n->is_integer()) fail(n, key, wrong_type(n, "an integer"));
    const auto x = *n->value<std::int64_t>();
    if (!r.contains(static_cast<double>(x)))
      fail(n, key, std::to_string(x) + " is out of range " + r.describe());
    v = static_cast<int>(x);
  }
  void seed(const char* key, std::uint64_t& v, const char*) override {
    const toml::node* n = find(key);
    if (!n) return;
    if (!n->is_integer()) fail(n, key, wrong_type(n, "an integer"));
    const auto x = *n->value<std::int64_t>();
    if (x < 0) fail(n, key, "must be >= 0");
    v = static_cast<std::uint64_t>(x);
  }
  void boolean(const char* key, bool& v, const char*) override {
    const toml::node* n = find(key);
    if (!n) return;
    if (!n->is_boolean()) fail(n, key, "expected true or false, got " + type_name(n));
    v = *n->value<bool>();
  }
  void text(const char* key, std::string& v, const char*) override {
    const toml::node* n = find(key);
    if (!n) return;
    if (!n->is_string()) fail(n, key, "expected a string, got " + type_name(n));
    v = *n->value<std::string>();
  }
  void vec3(const char* key, Vec3& v, const char*, const char*) override {
    if (const toml::node* n = find(key)) v = read_vec3(n, key);
  }
  void int_list(const char* key, std::vector<int>& v, const char*) override {
    const toml::node* n = find(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a) fail(n, key, "expected an array of integers, got " + type_name(n));
    v.clear();
    for (const toml::node& e : *a) {
      if (!e.is_integer()) fail(&e, key, "expected an array of integers");
      const std::int64_t x = *e.value<std::int64_t>();
      if (x < INT32_MIN || x > INT32_MAX)  // (4294967296 wrapped to 0)
        fail(&e, key, std::to_string(x) + " is not a tablet id (a 32-bit integer)");
      v.push_back(static_cast<int>(x));
    }
  }
  void choice(const char* key, int& v, std::initializer_list<const char*> names,
              const char*) override {
    const toml::node* n = find(key);
    if (!n) return;
    v = read_choice(n, key, names);
  }
  void number_or_auto(const char* key, double& v, Range r, const char*, const char*) override {
    const toml::node* n = find(key);
    if (!n) return;
    if (n->is_string()) {
      if (*n->value<std::string>() != "auto")
        fail(n, key, "expected a number or \"auto\", got \"" + *n->value<std::string>() + "\"");
      v = 0;
      return;
    }
    v = read_number(n, key, r);
  }
  void vec3_or_choice(const char* key, Vec3& v, int& mode,
                      std::initializer_list<const char*> names, int vector_mode, const char*,
                      const char*) override {
    const toml::node* n = find(key);
    if (!n) return;
    if (n->is_string()) {
      mode = read_choice(n, key, names);
    } else {
      v = read_vec3(n, key);
      mode = vector_mode;
    }
  }

  // Every key in the tree that no schema entry consumed is an error.
  void check_unknown(const toml::table& t, const std::string& prefix) const {
    for (auto&& [k, node] : t) {
      const std::string name(k.str());
      const std::string full = prefix.empty() ? name : prefix + "." + name;
      // A quoted key with a dot is one key of that name, never a path ("drum.rpm" = 5 beside
      // [drum] rpm = 50 was taken for the used drum.rpm and ignored).
      if (name.find('.') != std::string::npos)
        fail_at(&node, full, "unknown key: a quoted key with a dot names one key, not a path; "
                             "write it unquoted or in its table");
      const auto known_here = known_.find(prefix.empty() ? "" : prefix + ".");
      if (!used_.count(full) && !(known_here != known_.end() && known_here->second.count(name))) {
        std::string hint;
        if (known_here != known_.end()) {
          std::size_t best = 3;
          for (const auto& cand : known_here->second) {
            const std::size_t d = edit_distance(name, cand);
            if (d < best) {
              best = d;
              hint = " (did you mean '" + (prefix.empty() ? cand : prefix + "." + cand) + "'?)";
            }
          }
        }
        fail_at(&node, full, "unknown key" + hint);
      }
      if (const toml::table* sub = node.as_table()) check_unknown(*sub, full);
      if (const toml::array* arr = node.as_array(); arr && arr->is_array_of_tables())
        for (std::size_t i = 0; i < arr->size(); ++i)
          check_unknown(*arr->get(i)->as_table(), full + "[" + std::to_string(i) + "]");
    }
  }

  [[noreturn]] void fail_at(const toml::node* n, const std::string& full,
                            const std::string& msg) const {
    std::string where = origin_;
    // The key, a table above it or a key below it came from --set: blame the command line.
    if (const std::string* given = set_giving(overridden_, full))
      where = "command line (--set " + *given + ")";
    else if (n && n->source().begin.line > 0)
      where += ":" + std::to_string(n->source().begin.line);
    throw InputError(where + ": key '" + full + "': " + msg);
  }

  bool present(const std::string& full) const { return used_.count(full) > 0; }
  // The line of each key taken from the file (not from --set).
  const std::map<std::string, int, std::less<>>& key_lines() const { return lines_; }
  bool overridden(const std::string& full) const { return overridden_.count(full) > 0; }
  // The node of dotted key `full` ("spray.center", "planes[0].normal"), for its line; or null.
  const toml::node* node_at(const std::string& full) const {
    return stack_.front() ? toml::at_path(*stack_.front(), full).node() : nullptr;
  }

 private:
  const toml::node* find(const char* key) {
    known_[join(path_, "")].insert(key);
    const toml::table* t = stack_.back();
    if (!t) return nullptr;
    const toml::node* n = t->get(key);
    if (n) {
      const std::string full = join(path_, key);
      used_.insert(full);
      if (n->source().begin.line > 0 && !set_giving(overridden_, full))
        lines_[full] = static_cast<int>(n->source().begin.line);
    }
    return n;
  }
  [[noreturn]] void fail(const toml::node* n, const char* key, const std::string& msg) const {
    fail_at(n, join(path_, key), msg);
  }
  // A wrong type, said with what would have been right: a --set value that is not a TOML number
  // arrives as a string (".5", "5.", "1e400" read "expected a number, got a string").
  static std::string wrong_type(const toml::node* n, const char* expected) {
    std::string text = std::string("expected ") + expected + ", got " + type_name(n);
    if (const auto* str = n->as_string()) {
      const std::string& v = str->get();
      char* end = nullptr;
      std::strtod(v.c_str(), &end);
      if (!v.empty() && end == v.c_str() + v.size())
        text += " '" + v + "', which is not a TOML number: write digits on both sides of a " +
                "decimal point (0.5, 5.0), integers within +-9.2e18, numbers within +-1.8e308";
    }
    return text;
  }
  static std::string type_name(const toml::node* n) {
    switch (n->type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date/time";
    }
  }
  double read_number(const toml::node* n, const char* key, Range r) const {
    if (!n->is_number()) fail(n, key, wrong_type(n, "a number"));
    const double x = *n->value<double>();
    if (!std::isfinite(x)) fail(n, key, "must be finite");
    if (!r.contains(x)) fail(n, key, format_toml_double(x) + " is out of range " + r.describe());
    return x;
  }
  Vec3 read_vec3(const toml::node* n, const char* key) const {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(n, key, "expected an array of 3 numbers [x, y, z]");
    double c[3];
    for (int i = 0; i < 3; ++i) {
      const toml::node* e = a->get(i);
      if (!e->is_number()) fail(n, key, "expected an array of 3 numbers [x, y, z]");
      c[i] = *e->value<double>();
      if (!std::isfinite(c[i])) fail(n, key, "components must be finite");
    }
    return {c[0], c[1], c[2]};
  }
  int read_choice(const toml::node* n, const char* key,
                  std::initializer_list<const char*> names) const {
    const std::string allowed = quoted_list(names);
    if (!n->is_string()) fail(n, key, "expected one of " + allowed + ", got " + type_name(n));
    const std::string s = *n->value<std::string>();
    int idx = 0;
    for (const char* nm : names) {
      if (s == nm) return idx;
      ++idx;
    }
    fail(n, key, toml_quote(s) + " is not one of " + allowed);
  }

  std::string origin_;
  std::set<std::string> overridden_;
  std::vector<const toml::table*> stack_;
  std::vector<std::string> path_;
  std::set<std::string> used_;
  std::map<std::string, int, std::less<>> lines_;
  std::map<std::string, std::set<std::string>> known_;  // table prefix "a.b." -> keys
};

// ---------------------------------------------------------------------------------------------
// Writer: emits every key with its current value.
class TomlWriter final : public SchemaVisitor {
 public:
  std::string str() const { return out_.str(); }
  void set_active(bool active) override { active_ = active; }
  void begin_table(const char* name, const char*) override {
    path_.emplace_back(name);
    header_written_ = false;
  }
  void end_table() override {
    path_.pop_back();
    header_written_ = true;  // fields after a sub-table would need a fresh header
  }
  void table_array(const char* name, const char*, Scene& s, std::size_t (*size)(const Scene&),
                   void (*)(Scene&, std::size_t), ElementVisit visit) override {
    for (std::size_t k = 0; k < size(s); ++k) {
      out_ << "\n[[" << join(path_, name) << "]]\n";
      std::vector<std::string> saved;
      saved.swap(path_);
      header_written_ = true;
      visit(*this, s, k);
      path_.swap(saved);
    }
  }
  void number(const char* k, double& v, Range, const char*, const char*) override {
    line(k, format_toml_double(v));
  }
  void integer(const char* k, int& v, Range, const char*) override { line(k, std::to_string(v)); }
  void seed(const char* k, std::uint64_t& v, const char*) override { line(k, std::to_string(v)); }
  void boolean(const char* k, bool& v, const char*) override { line(k, v ? "true" : "false"); }
  void text(const char* k, std::string& v, const char*) override { line(k, toml_quote(v)); }
  void vec3(const char* k, Vec3& v, const char*, const char*) override { line(k, toml_vec(v)); }
  void int_list(const char* k, std::vector<int>& v, const char*) override {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    line(k, s + "]");
  }
  void choice(const char* k, int& v, std::initializer_list<const char*> names,
              const char*) override {
    line(k, toml_quote(names.begin()[v]));
  }
  void number_or_auto(const char* k, double& v, Range, const char*, const char*) override {
    line(k, v > 0 ? format_toml_double(v) : "\"auto\"");
  }
  void vec3_or_choice(const char* k, Vec3& v, int& mode, std::initializer_list<const char*> names,
                      int vector_mode, const char*, const char*) override {
    line(k, mode == vector_mode ? toml_vec(v) : toml_quote(names.begin()[mode]));
  }

 private:
  void line(const char* key, const std::string& value) {
    if (!header_written_ && !path_.empty()) {
      out_ << "\n[" << join(std::vector<std::string>(path_.begin(), path_.end() - 1), path_.back())
           << "]\n";
      header_written_ = true;
    }
    out_ << (active_ ? "" : "# (not used by this scene) ") << key << " = " << value << "\n";
  }
  std::ostringstream out_;
  std::vector<std::string> path_;
  bool header_written_ = true;
  bool active_ = true;
};

// ---------------------------------------------------------------------------------------------
// Markdown reference.
class DocWriter final : public SchemaVisitor {
 public:
  std::string str() const { return out_.str(); }
  void begin_table(const char* name, const char* doc) override {
    path_.emplace_back(name);
    out_ << "\n### `[" << join(std::vector<std::string>(path_.begin(), path_.end() - 1), name)
         << "]`\n\n" << doc << "\n\n";
    table_open_ = false;
  }
  void end_table() override { path_.pop_back(); table_open_ = false; }
  void table_array(const char* name, const char* doc, Scene& s, std::size_t (*)(const Scene&),
                   void (*resize)(Scene&, std::size_t), ElementVisit visit) override {
    out_ << "\n### `[[" << join(path_, name) << "]]`\n\n" << doc << "\n\n";
    table_open_ = false;
    resize(s, 1);
    visit(*this, s, 0);
    resize(s, 0);
    table_open_ = false;
  }
  void number(const char* k, double& v, Range r, const char* unit, const char* doc) override {
    row(k, "number", format_toml_double(v), r.describe(), unit, doc);
  }
  void integer(const char* k, int& v, Range r, const char* doc) override {
    row(k, "integer", std::to_string(v), r.describe(), "-", doc);
  }
  void seed(const char* k, std::uint64_t& v, const char* doc) override {
    row(k, "integer", std::to_string(v), ">= 0", "-", doc);
  }
  void boolean(const char* k, bool& v, const char* doc) override {
    row(k, "boolean", v ? "true" : "false", "", "-", doc);
  }
  void text(const char* k, std::string& v, const char* doc) override {
    row(k, "string", toml_quote(v), "", "-", doc);
  }
  void vec3(const char* k, Vec3& v, const char* unit, const char* doc) override {
    row(k, "[x, y, z]", toml_vec(v), "", unit, doc);
  }
  void int_list(const char* k, std::vector<int>& v, const char* doc) override {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    row(k, "integer array", s + "]", "", "-", doc);
  }
  void choice(const char* k, int& v, std::initializer_list<const char*> names,
              const char* doc) override {
    const std::string allowed = quoted_list(names);
    row(k, "string", toml_quote(names.begin()[v]), allowed, "-", doc);
  }
  void number_or_auto(const char* k, double& v, Range r, const char* unit,
                      const char* doc) override {
    row(k, "number or \"auto\"", v > 0 ? format_toml_double(v) : "\"auto\"", r.describe(), unit, doc);
  }
  void vec3_or_choice(const char* k, Vec3& v, int& mode, std::initializer_list<const char*> names,
                      int vector_mode, const char* unit, const char* doc) override {
    const std::string allowed = quoted_list(names);
    row(k, "string or [x, y, z]",
        mode == vector_mode ? toml_vec(v) : toml_quote(names.begin()[mode]),
        allowed + " or a vector", unit, doc);
  }

 private:
  void row(const char* key, const char* type, const std::string& def, const std::string& range,
           const char* unit, const char* doc) {
    if (!table_open_) {
      out_ << "| key | type | default | allowed | unit | meaning |\n|---|---|---|---|---|---|\n";
      table_open_ = true;
    }
    out_ << "| `" << key << "` | " << type << " | `" << def << "` | " << range << " | " << unit
         << " | " << doc << " |\n";
  }
  std::ostringstream out_;
  std::vector<std::string> path_;
  bool table_open_ = false;
};

// Applies one --set key.path=value to the tree. A value that is not TOML is taken as a string.
// `earlier`: the keys set by the overrides before this one.
std::string apply_override(toml::table& root, const std::string& assignment,
                           const std::set<std::string>& earlier) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + assignment + ": expected key.path=value");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  if (key.back() == '.' || key.front() == '.')
    throw InputError("--set " + assignment + ": bad key path '" + key + "'");
  if (value.find_first_of("\r\n") != std::string::npos)
    throw InputError("--set " + key + "=...: the value spans lines; give one value");
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty() || p.find_first_of("[] ") != std::string::npos)
      throw InputError("--set " + assignment + ": bad key path '" + key + "'");
    parts.push_back(p);
  }
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table())
      throw InputError("--set " + assignment + ": '" + parts[i] + "' is not a table");
    t = n->as_table();
  }
  // Keys that exclude each other: overriding one drops the others the file gave; two given on
  // the command line contradict each other (the last one used to win silently).
  if (parts.size() == 2 && parts[0] == "tablets" &&
      (parts[1] == "count" || parts[1] == "fill" || parts[1] == "initial"))
    for (const char* other : {"count", "fill", "initial"}) {
      if (parts[1] == other) continue;
      if (earlier.count(std::string("tablets.") + other))
        throw InputError("--set " + key + ": tablets." + other + " is also set, and they exclude "
                         "each other (tablets.count, tablets.fill, tablets.initial); give one");
      t->erase(other);
    }
  toml::table parsed = parse_set_value(key, value);
  parsed.get("v")->visit([&](auto& x) { t->insert_or_assign(parts.back(), x); });
  return key;
}

void validate(Scene& s, const TomlReader& r) {
  auto fail = [&](const std::string& key, const std::string& msg) {
    r.fail_at(r.node_at(key), key, msg);
  };
  if (r.present("tablets.count") && r.present("tablets.fill"))
    fail("tablets.count", "tablets.count and tablets.fill are exclusive; give one");
  if (!s.tablets.initial_contacts.empty() && s.tablets.initial.empty())
    fail("tablets.initial_contacts",
         "needs tablets.initial (the springs are of that file's tablets)");
  if (!s.tablets.initial.empty() && (r.present("tablets.count") || r.present("tablets.fill")))
    fail("tablets.initial", "tablets.initial replaces count/fill; remove those keys");
  // (named no line, and a key not in the file, when the fill was given; 2026-12-17 walkthrough)
  if (!s.drum.enabled && s.tablets.count == 0 && s.tablets.initial.empty()) {
    if (r.present("tablets.fill"))
      fail("tablets.fill",
           "a fill is a fraction of the drum's volume, and drum.enabled = false: give "
           "tablets.count or tablets.initial instead");
    fail("drum.enabled",
         "without a drum the number of tablets does not follow from a fill: give tablets.count "
         "or tablets.initial");
  }
  if (s.tablets.diameter_std > 0.25 * s.tablets.diameter)
    fail("tablets.diameter_std", "must be <= 0.25 x tablets.diameter");
  for (std::size_t k = 0; k < s.planes.size(); ++k) {
    const double len = norm(s.planes[k].normal);
    const std::string key = "planes[" + std::to_string(k) + "]";
    if (!r.node_at(key + ".normal") && !(len > 0))  // (named no line: the key has none)
      r.fail_at(r.node_at(key), key + ".normal", "missing: every plane needs its normal");
    if (!(len > 0)) fail(key + ".normal", "must be non-zero");
    s.planes[k].normal = s.planes[k].normal / len;
  }
  if (s.spray.direction_mode == SprayDirection::kVector) {
    const double len = norm(s.spray.direction);
    if (!(len > 0)) fail("spray.direction", "must be non-zero");
    s.spray.direction = s.spray.direction / len;
    // The nozzle sprays down onto the bed: a beam level with or against gravity reaches the
    // tablets from below or from the side, through the bed (it gave plausible statistics for a
    // beam sprayed upwards; 2026-12-17 walkthrough).
    if (norm(s.world.gravity) > 0 && !(dot(s.spray.direction, normalized(s.world.gravity)) > 0))
      fail("spray.direction",
           "must point downwards (a positive component along world.gravity), from the nozzle "
           "onto the bed; this one is level or points upwards and would spray the bed from "
           "below");
  }
  // A beam given as a point and a fixed direction that passes wide of the drum would leave
  // every tablet unsprayed (a "surface-normal" direction moves with the bed: checked at the
  // end of a run, where a zone that never caught a tablet gets a warning).
  if (s.drum.enabled && s.spray.center_mode == SprayCenter::kPoint &&
      s.spray.direction_mode != SprayDirection::kSurfaceNormal) {
    const bool vertical = s.spray.direction_mode == SprayDirection::kVertical;
    if (!vertical || norm(s.world.gravity) > 0) {
      const Vec3 dir = vertical ? normalized(s.world.gravity) : s.spray.direction;
      const double miss = line_distance_to_drum(s.spray.center, dir, 0.5 * s.drum.diameter,
                                                0.5 * s.drum.length);
      if (!(miss < 0.5 * s.spray.diameter)) {  // (NaN too: a point at 1e300 overflowed it)
        char why[240];
        std::snprintf(why, sizeof why,
                      "the spray beam through this point along spray.direction passes %.3g m "
                      "from the drum, wider than its radius (spray.diameter / 2 = %.3g m): it "
                      "would never reach a tablet",
                      miss, 0.5 * s.spray.diameter);
        if (!std::isfinite(miss))
          std::snprintf(why, sizeof why,
                        "a point this far out (%g, %g, %g m) leaves no beam to the drum to "
                        "compute: give the nozzle's point near the drum",
                        s.spray.center.x, s.spray.center.y, s.spray.center.z);
        fail("spray.center", why);
      }
    }
  }
  if (s.drum.enabled && s.tablets.diameter >= 0.5 * s.drum.diameter) {
    // Blame the key the command line changed, if it changed one of the two.
    const bool drum_set = r.overridden("drum.diameter") && !r.overridden("tablets.diameter");
    char why[160];
    std::snprintf(why, sizeof why,
                  "tablets must be smaller than half the drum diameter (tablets.diameter = %g m, "
                  "drum.diameter = %g m)",
                  s.tablets.diameter, s.drum.diameter);
    fail(drum_set ? "drum.diameter" : "tablets.diameter", why);
  }
  // A zone wider than the drum holds every surface tablet at once: no spray to pass through
  // (1 m and 1e300 m in the 40 mm drum gave the same statistics, exit 0; 2026-12-17 audit).
  if (s.drum.enabled && s.spray.diameter > s.drum.diameter) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "the spray zone is wider than the drum (spray.diameter = %g m, drum.diameter "
                  "= %g m): it would hold the whole bed surface",
                  s.spray.diameter, s.drum.diameter);
    // Blame the key the command line changed, if it changed one of the two.
    const bool drum_set = r.overridden("drum.diameter") && !r.overridden("spray.diameter");
    fail(drum_set ? "drum.diameter" : "spray.diameter", why);
  }
  // Settings that leave the analysis nothing (it used to report 0 samples and exit 0).
  char buf[160];
  if (s.analysis.start >= s.simulation.duration) {
    std::snprintf(buf, sizeof buf, "%g s leaves no time to analyse: simulation.duration = %g s",
                  s.analysis.start, s.simulation.duration);
    fail("analysis.start", buf);
  }
  // (it gave exit 0 with every fit field null)
  if (s.analysis.cov_fit_start >= s.simulation.duration - s.analysis.start) {
    std::snprintf(buf, sizeof buf,
                  "%g s leaves the CoV fit no time: the analysed time (simulation.duration - "
                  "analysis.start) is %g s",
                  s.analysis.cov_fit_start, s.simulation.duration - s.analysis.start);
    fail("analysis.cov_fit_start", buf);
  }
  // (with a relative tolerance: 0.3 - 0.1 is 0.19999999999999998, and 0.2 s is fine there)
  if (s.output.sample_interval > (s.simulation.duration - s.analysis.start) * (1 + 1e-9)) {
    std::snprintf(buf, sizeof buf,
                  "%g s is longer than the analysed time (simulation.duration - analysis.start "
                  "= %g s)",
                  s.output.sample_interval, s.simulation.duration - s.analysis.start);
    fail("output.sample_interval", buf);
  }
}

Scene parse_tree(toml::table& root, const std::string& origin,
                 const std::vector<std::string>& overrides) {
  std::set<std::string> overridden;
  for (const auto& o : overrides) overridden.insert(apply_override(root, o, overridden));
  Scene scene;
  TomlReader reader(root, origin, overridden);
  visit_scene(reader, scene);
  reader.check_unknown(root, "");
  validate(scene, reader);
  scene.set_keys.assign(overridden.begin(), overridden.end());
  scene.key_lines = reader.key_lines();
  return scene;
}

}  // namespace

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Shortest text that reads back as the same double, always a TOML float.
std::string toml_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {  // other control characters: \uXXXX
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string format_toml_double(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, end);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

namespace {
// parse_scene, and for a scene file (require_keys) also refusing one with no keys at all.
Scene parse_scene_text(std::string_view text, const std::string& origin,
                       const std::vector<std::string>& overrides, bool require_keys) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw InputError(origin + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": TOML syntax error: " +
                     std::string(e.description()));
  }
  // A file with no keys at all (empty, blanks or comments: a failed copy, a truncated file) ran
  // the default scene silently. Every key has a default, but not the whole file.
  if (require_keys && root.empty())
    throw InputError(origin + ": the scene file has no keys (empty, or only comments); give "
                     "at least the tables you mean, e.g. a copy of scenes/yamane1995.toml");
  Scene scene = parse_tree(root, origin, overrides);
  // The name is a directory name (runs/<name>): a file "...toml" gave "..", the working
  // directory's parent.
  scene.name = std::filesystem::path(origin).stem().string();
  if (scene.name.empty() || scene.name == "." || scene.name == "..") scene.name = "scene";
  return scene;
}
}  // namespace

Scene parse_scene(std::string_view text, const std::string& origin,
                  const std::vector<std::string>& overrides) {
  return parse_scene_text(text, origin, overrides, false);
}

std::string resolved_scene_name(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return "";
  const std::string head = "# drumsim resolved scene '";
  if (line.rfind(head, 0) != 0) return "";
  const std::size_t end = line.find('\'', head.size());
  if (end == std::string::npos) return "";
  const std::string name = line.substr(head.size(), end - head.size());
  // Only what a file stem can be (a run directory's name: runs/<name>).
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
    return "";
  return name;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": scene file not found");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open scene file for reading");
  // At most kMaxSceneBytes (a scene is a few kB; /dev/zero was read until memory ran out).
  constexpr std::size_t kMaxSceneBytes = 16 << 20;
  std::string text;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxSceneBytes)
      throw InputError(path + ": larger than 16 MiB; not a scene file");
  }
  Scene scene = parse_scene_text(text, path, overrides, true);
  scene.source_path = path;
  // A relative CSV path is relative to the scene file, or given with --set, to the working
  // directory; made absolute, so that scene.resolved.toml (read from the run directory by
  // --resume) names the same file.
  for (auto [key, file] : initial_files(scene)) {
    if (file->empty() || !fs::path(*file).is_relative()) continue;
    const auto& set = scene.set_keys;
    const bool from_command_line = std::find(set.begin(), set.end(), key) != set.end();
    const fs::path base =
        from_command_line ? fs::current_path(ec) : fs::absolute(fs::path(path).parent_path(), ec);
    *file = (base / *file).lexically_normal().string();
  }
  return scene;
}

std::string scene_to_toml(const Scene& scene) {
  Scene copy = scene;
  TomlWriter w;
  visit_scene(w, copy);
  return "# drumsim resolved scene '" + scene.name + "': every key, defaults filled in.\n" +
         w.str();
}

std::string scene_schema_markdown() {
  Scene defaults;
  DocWriter w;
  visit_scene(w, defaults);
  return w.str();
}

toml::table parse_set_value(const std::string& key, const std::string& value) {
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", value);
    return parsed;
  }
  const auto* text = parsed.get("v")->as_string();
  const bool hash_kept = text && text->get().find('#') != std::string::npos;
  if (value.find('#') != std::string::npos && !hash_kept)
    throw InputError("command line (--set " + key + "=" + value + "): '#' starts a TOML comment, "
                     "so the value would be cut there; quote it (\"...\") if it is text");
  return parsed;
}

}  // namespace drumsim
