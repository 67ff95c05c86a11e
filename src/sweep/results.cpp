#include "sweep/results.h"

#include <map>
#include <set>

#include "io/atomic_file.h"

namespace drumsim {
namespace {

void flatten_into(const nlohmann::json& j, const std::string& prefix,
                  std::vector<std::pair<std::string, std::string>>& out) {
  auto name = [&](const std::string& k) { return prefix.empty() ? k : prefix + "." + k; };
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) flatten_into(it.value(), name(it.key()), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) flatten_into(j[i], name(std::to_string(i)), out);
  } else if (j.is_null()) {
    out.emplace_back(prefix, "");
  } else if (j.is_string()) {
    out.emplace_back(prefix, j.get<std::string>());
  } else {
    out.emplace_back(prefix, j.dump());
  }
}

// RFC 4180 field: quoted when it holds a comma, quote or line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string unquoted(const std::string& toml_value) {
  if (toml_value.size() >= 2 && toml_value.front() == '"' && toml_value.back() == '"')
    return toml_value.substr(1, toml_value.size() - 2);
  return toml_value;
}

const char* status_name(RunStatus s) {
  switch (s) {
    case RunStatus::kDone: return "done";
    case RunStatus::kFailed: return "failed";
    case RunStatus::kInterrupted: return "interrupted";
    case RunStatus::kPending: break;
  }
  return "pending";
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> flatten_summary(const nlohmann::json& summary) {
  std::vector<std::pair<std::string, std::string>> out;
  flatten_into(summary, "", out);
  return out;
}

nlohmann::json study_manifest(const Study& st, const std::vector<int>& selected,
                              const std::vector<std::pair<std::string, std::string>>& skipped) {
  nlohmann::json j;
  j["name"] = st.name;
  j["title"] = st.title;
  j["study_file"] = st.path;
  j["base_scene"] = st.base_scene;
  j["backends"] = st.backends;
  j["seeds"] = st.seeds;
  j["factor_keys"] = st.factor_keys;
  j["trace_case"] = st.points[st.trace_point].id;
  nlohmann::json series = nlohmann::json::array();
  for (const StudySeries& s : st.series) {
    nlohmann::json axes = nlohmann::json::array();
    for (const StudyAxis& a : s.vary) {
      std::vector<std::string> values;
      for (const auto& v : a.values) values.push_back(unquoted(v));
      axes.push_back({{"key", a.key}, {"values", values}, {"labels", a.labels}});
    }
    nlohmann::json set = nlohmann::json::object();
    for (const StudySetting& x : s.set) set[x.key] = unquoted(x.value);
    series.push_back({{"name", s.name}, {"title", s.title}, {"vary", axes}, {"set", set}});
  }
  j["series"] = series;
  nlohmann::json points = nlohmann::json::array();
  for (const StudyPoint& p : st.points) {
    nlohmann::json factors = nlohmann::json::object();
    for (const auto& [k, v] : p.factors) factors[k] = unquoted(v);
    points.push_back({{"id", p.id}, {"series", p.series}, {"factors", factors},
                      {"backends", p.backends}});
  }
  j["cases"] = points;
  nlohmann::json runs = nlohmann::json::array();
  for (int k : selected) {
    const StudyRun& r = st.runs[k];
    runs.push_back({{"case", st.points[r.point].id}, {"backend", r.backend}, {"seed", r.seed},
                    {"dir", r.dir}, {"estimated_particle_steps", r.cost}});
  }
  j["runs"] = runs;
  nlohmann::json skip = nlohmann::json::object();
  for (const auto& [b, why] : skipped) skip[b] = why;
  j["skipped_backends"] = skip;
  return j;
}

void write_results_csv(const std::string& path, const Study& st, const std::vector<int>& selected,
                       const SweepReport& report) {
  // The union of every summary field, sorted.
  std::vector<std::vector<std::pair<std::string, std::string>>> flat(selected.size());
  std::set<std::string> fields;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    if (report.results[i].status != RunStatus::kDone) continue;
    flat[i] = flatten_summary(report.results[i].summary);
    for (const auto& [k, v] : flat[i]) fields.insert(k);
  }
  // The leading columns already say these.
  for (const char* k : {"case", "series", "backend", "seed", "status", "dir", "error"}) {
    fields.erase(k);
  }

  // One line from its fields (appending, which also avoids a GCC 12 -Wrestrict false alarm).
  auto line = [](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c) s += ',';
      s += csv_field(cells[c]);
    }
    s += '\n';
    return s;
  };
  AtomicFile f(path);
  std::vector<std::string> header = {"case", "series", "backend", "seed", "status", "dir", "error"};
  header.insert(header.end(), st.factor_keys.begin(), st.factor_keys.end());
  header.insert(header.end(), fields.begin(), fields.end());
  f.write(line(header));
  for (std::size_t i = 0; i < selected.size(); ++i) {
    const StudyRun& run = st.runs[selected[i]];
    const StudyPoint& p = st.points[run.point];
    const RunResult& r = report.results[i];
    std::vector<std::string> cells = {p.id, join(p.series, ";"), run.backend,
                                      std::to_string(run.seed), status_name(r.status), run.dir,
                                      r.error};
    for (const std::string& k : st.factor_keys) cells.push_back(unquoted(p.factors.at(k)));
    const std::map<std::string, std::string> values(flat[i].begin(), flat[i].end());
    for (const std::string& k : fields) {
      const auto it = values.find(k);
      cells.push_back(it == values.end() ? std::string() : it->second);
    }
    f.write(line(cells));
  }
  f.commit();
}

}  // namespace drumsim
