#include "io/tablet_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "io/input_file.h"

namespace drumsim {
namespace {

// Splits a CSV line and parses every field as a finite double.
class CsvLineParser {
 public:
  CsvLineParser(std::string path, const char* header) : path_(std::move(path)), header_(header) {
    for (std::string_view h = header;;) {
      const auto c = h.find(',');
      names_.emplace_back(h.substr(0, c));
      if (c == std::string_view::npos) break;
      h.remove_prefix(c + 1);
    }
  }
  void check_header(const std::string& line, long line_no) const {
    std::string l = line;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    if (l != header_)
      throw InputError(path_ + ":" + std::to_string(line_no) + ": expected header '" + header_ +
                       "', got '" + l.substr(0, 80) + "'");
  }
  // Parses into values_; returns false for a blank line.
  bool parse(const std::string& line, long line_no) {
    std::string_view s = line;
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    if (s.find_first_not_of(" \t") == std::string_view::npos) return false;
    values_.clear();
    for (std::size_t col = 0;; ++col) {
      const auto c = s.find(',');
      std::string_view field = s.substr(0, c);
      while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
      while (!field.empty() && field.back() == ' ') field.remove_suffix(1);
      const std::string where = path_ + ":" + std::to_string(line_no) + ": column '" +
                                (col < names_.size() ? names_[col] : "?") + "'";
      if (col >= names_.size())
        throw InputError(path_ + ":" + std::to_string(line_no) + ": too many columns (expected " +
                         std::to_string(names_.size()) + ")");
      double v = 0;
      const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
      if (ec != std::errc() || end != field.data() + field.size() || field.empty())
        throw InputError(where + ": '" + std::string(field) + "' is not a number");
      if (!std::isfinite(v)) throw InputError(where + ": value must be finite");
      values_.push_back(v);
      if (c == std::string_view::npos) break;
      s.remove_prefix(c + 1);
    }
    if (values_.size() != names_.size())
      throw InputError(path_ + ":" + std::to_string(line_no) + ": expected " +
                       std::to_string(names_.size()) + " columns, got " +
                       std::to_string(values_.size()));
    return true;
  }
  double operator[](std::size_t k) const { return values_[k]; }
  int integer(std::size_t k, long line_no) const {
    const double v = values_[k];
    if (v != std::floor(v) || std::abs(v) > 2e9)
      throw InputError(path_ + ":" + std::to_string(line_no) + ": column '" + names_[k] +
                       "': expected an integer id");
    return static_cast<int>(v);
  }

 private:
  std::string path_;
  std::string header_;
  std::vector<std::string> names_;
  std::vector<double> values_;
};

}  // namespace

TabletSet read_initial_csv(const std::string& path) {
  std::ifstream in = open_input(path, "initial tablets CSV");
  return read_initial_csv(in, path);
}

TabletSet read_initial_csv(std::istream& in, const std::string& path) {
  CsvLineParser p(path, kInitialHeader);
  std::string line;
  long line_no = 1;
  if (!std::getline(in, line)) throw InputError(path + ": empty file (expected a CSV header)");
  p.check_header(line, line_no);
  TabletSet t;
  std::unordered_map<int, long> line_of;  // ids, with their lines
  while (std::getline(in, line)) {
    ++line_no;
    if (!p.parse(line, line_no)) continue;
    const int id = p.integer(0, line_no);
    if (const auto [at, fresh] = line_of.emplace(id, line_no); !fresh)
      throw InputError(path + ":" + std::to_string(line_no) + ": duplicate id " +
                       std::to_string(id) + " (first on line " + std::to_string(at->second) +
                       ")");
    if (!(p[10] > 0))
      throw InputError(path + ":" + std::to_string(line_no) + ": column 'r': radius must be > 0");
    t.id.push_back(id);
    for (int d = 0; d < 3; ++d) {
      t.pos.push_back(p[1 + d]);
      t.vel.push_back(p[4 + d]);
      t.omega.push_back(p[7 + d]);
    }
    t.radius.push_back(p[10]);
    t.source_line.push_back(line_no);
  }
  if (t.size() == 0) throw InputError(path + ": no tablets (only a header)");
  return t;
}

void write_initial_csv(const std::string& path, const State& s, const Model& m) {
  AtomicFile f(path);
  f.write(std::string(kInitialHeader) + "\n");
  for (int i = 0; i < s.n; ++i) {
    const double* x = &s.pos[3 * i];
    const double* v = &s.vel[3 * i];
    const double* w = &s.omega[3 * i];
    f.printf("%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", s.id[i], x[0],
             x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], m.radius[i]);
  }
  f.commit();
}

void write_contacts_csv(const std::string& path, const ContactHistory& h,
                        std::span<const int> id) {
  AtomicFile f(path);
  f.write(std::string(kContactsHeader) + "\n");
  for (const ContactHistory::Pair& p : h.pairs)
    f.printf("0,%d,%d,%.17g,%.17g,%.17g\n", id[p.i], id[p.j], p.spring[0], p.spring[1],
             p.spring[2]);
  const std::size_t n = id.size(), walls = static_cast<std::size_t>(h.walls);
  for (std::size_t i = 0; i < n && h.wall_springs.size() == 3 * walls * n; ++i)
    for (std::size_t w = 0; w < walls; ++w) {
      const double* s = &h.wall_springs[3 * (walls * i + w)];
      if (s[0] != 0 || s[1] != 0 || s[2] != 0)
        f.printf("1,%d,%zu,%.17g,%.17g,%.17g\n", id[i], w, s[0], s[1], s[2]);
    }
  f.commit();
}

ContactHistory read_contacts_csv(const std::string& path, std::span<const int> id, int walls,
                                 const ContactCheck& apart) {
  std::ifstream in = open_input(path, "contacts CSV");
  CsvLineParser p(path, kContactsHeader);
  std::string line;
  long line_no = 1;
  if (!std::getline(in, line)) throw InputError(path + ": empty file (expected a CSV header)");
  p.check_header(line, line_no);
  std::map<int, int> index;  // id -> tablet index
  for (std::size_t i = 0; i < id.size(); ++i) index[id[i]] = static_cast<int>(i);
  ContactHistory h;
  h.walls = walls;
  h.wall_springs.assign(3 * static_cast<std::size_t>(walls) * id.size(), 0.0);
  std::set<std::pair<int, int>> pairs, wall_rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (!p.parse(line, line_no)) continue;
    const std::string at = path + ":" + std::to_string(line_no) + ": ";
    const int kind = p.integer(0, line_no), who = p.integer(1, line_no),
              other = p.integer(2, line_no);
    const auto it = index.find(who);
    if (it == index.end())
      throw InputError(at + "column 'id': " + std::to_string(who) + " is no tablet of the packing");
    const double spring[3] = {p[3], p[4], p[5]};
    if (kind == 0) {
      const auto jt = index.find(other);
      if (jt == index.end() || jt->second == it->second)
        throw InputError(at + "column 'other': " + std::to_string(other) +
                         (jt == index.end() ? " is no tablet of the packing"
                                            : " is the tablet itself"));
      const int i = std::min(it->second, jt->second), j = std::max(it->second, jt->second);
      if (!pairs.insert({i, j}).second)
        throw InputError(at + "the contact of tablets " + std::to_string(who) + " and " +
                         std::to_string(other) + " is given twice");
      if (apart) {
        const std::string why = apart(0, it->second, jt->second);
        if (!why.empty())
          throw InputError(at + "the contact of tablets " + std::to_string(who) + " and " +
                           std::to_string(other) + ": " + why);
      }
      const double sign = it->second == i ? 1.0 : -1.0;  // on i's side
      h.pairs.push_back({i, j, {sign * spring[0], sign * spring[1], sign * spring[2]}});
    } else if (kind == 1) {
      if (other < 0 || other >= walls)
        throw InputError(at + "column 'other': wall " + std::to_string(other) +
                         " (the scene has walls 0.." + std::to_string(walls - 1) + ")");
      if (!wall_rows.insert({it->second, other}).second)
        throw InputError(at + "the contact of tablet " + std::to_string(who) + " and wall " +
                         std::to_string(other) + " is given twice");
      if (apart) {
        const std::string why = apart(1, it->second, other);
        if (!why.empty())
          throw InputError(at + "the contact of tablet " + std::to_string(who) + " and wall " +
                           std::to_string(other) + ": " + why);
      }
      for (int c = 0; c < 3; ++c)
        h.wall_springs[3 * (static_cast<std::size_t>(walls) * it->second + other) + c] = spring[c];
    } else {
      throw InputError(at + "column 'kind': " + std::to_string(kind) +
                       " (0 = a pair of tablets, 1 = a tablet and a wall)");
    }
  }
  std::sort(h.pairs.begin(), h.pairs.end(), pair_before);
  return h;
}

void write_trajectory_frame(AtomicFile& f, const FrameView& fr, int precision) {
  const int p = precision;
  for (int i = 0; i < fr.n; ++i) {
    const double* x = &fr.pos[3 * i];
    const double zero[3] = {0, 0, 0};
    const double* v = fr.vel ? &fr.vel[3 * i] : zero;
    const double* w = fr.omega ? &fr.omega[3 * i] : zero;
    f.printf("%.*g,%d,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g\n", 12, fr.t, fr.id[i], p,
             x[0], p, x[1], p, x[2], p, v[0], p, v[1], p, v[2], p, w[0], p, w[1], p, w[2], p,
             fr.radius[i]);
  }
}

void read_trajectory_csv(const std::string& path,
                         const std::function<void(const Frame&)>& on_frame) {
  std::ifstream in = open_input(path, "trajectory CSV");
  read_trajectory_csv(in, path, on_frame);
}

void read_trajectory_csv(std::istream& in, const std::string& path,
                         const std::function<void(const Frame&)>& on_frame) {
  CsvLineParser p(path, kTrajectoryHeader);
  std::string line;
  long line_no = 1;
  if (!std::getline(in, line)) throw InputError(path + ": empty file (expected a CSV header)");
  p.check_header(line, line_no);
  Frame fr;
  bool open = false;
  std::unordered_map<int, long> line_of;  // the frame's ids, with their lines
  auto flush = [&] {
    if (open) on_frame(fr);
    fr = Frame{};
    open = false;
    line_of.clear();
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (!p.parse(line, line_no)) continue;
    if (open && p[0] != fr.t) {
      if (p[0] < fr.t)
        throw InputError(path + ":" + std::to_string(line_no) + ": time goes backwards");
      flush();
    }
    if (!open) {
      fr.t = p[0];
      open = true;
    }
    fr.id.push_back(p.integer(1, line_no));
    if (const auto [at, fresh] = line_of.emplace(fr.id.back(), line_no); !fresh) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    ":%ld: tablet id %d appears twice in the frame at t = %g s (first on line %ld)",
                    line_no, fr.id.back(), fr.t, at->second);
      throw InputError(path + buf);
    }
    for (int d = 0; d < 3; ++d) {
      fr.pos.push_back(p[2 + d]);
      fr.vel.push_back(p[5 + d]);
      fr.omega.push_back(p[8 + d]);
    }
    if (!(p[11] > 0))
      throw InputError(path + ":" + std::to_string(line_no) + ": column 'r': radius must be > 0");
    fr.radius.push_back(p[11]);
  }
  flush();
}

}  // namespace drumsim
