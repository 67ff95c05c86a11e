#include "io/tablet_csv.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <string_view>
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
  std::set<int> seen;
  while (std::getline(in, line)) {
    ++line_no;
    if (!p.parse(line, line_no)) continue;
    const int id = p.integer(0, line_no);
    if (!seen.insert(id).second)
      throw InputError(path + ":" + std::to_string(line_no) + ": duplicate id " +
                       std::to_string(id));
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
  auto flush = [&] {
    if (open) on_frame(fr);
    fr = Frame{};
    open = false;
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
