#include "io/lammps_dump.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numeric>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "io/input_file.h"

namespace drumsim {
namespace {

// Frame and FrameView count atoms in an int.
constexpr long long kMaxAtoms = 2147483647;
// Rows reserved before they are read.
constexpr long long kReserveAtoms = 65536;

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// Line reader that knows where it is.
class DumpReader {
 public:
  DumpReader(std::istream& in, const std::string& path) : path_(path), in_(in) {}
  // Next line; false at end of file.
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  std::string must_next(const std::string& what) {
    std::string line;
    if (!next(line)) fail("file ends where " + what + " was expected");
    return line;
  }
  [[noreturn]] void fail(const std::string& msg) const {
    throw InputError(path_ + ":" + std::to_string(line_no_) + ": " + msg);
  }
  double number(std::string_view f, const std::string& what) const {
    double v = 0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (ec != std::errc() || end != f.data() + f.size())
      fail(what + ": '" + std::string(f) + "' is not a number");
    if (!std::isfinite(v)) fail(what + ": value must be finite");
    return v;
  }
  long long integer(std::string_view f, const std::string& what) const {
    long long v = 0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (ec != std::errc() || end != f.data() + f.size())
      fail(what + ": '" + std::string(f) + "' is not an integer");
    return v;
  }

 private:
  std::string path_;
  std::istream& in_;
  long line_no_ = 0;
};

// Where each needed quantity sits in an ATOMS row (-1 = absent).
struct Columns {
  int id = -1, pos[3] = {-1, -1, -1}, vel[3] = {-1, -1, -1}, omega[3] = {-1, -1, -1};
  int radius = -1;
  bool scaled = false, diameter = false;
  std::size_t count = 0;
};

Columns map_columns(const std::vector<std::string_view>& names, const DumpReader& r) {
  Columns c;
  c.count = names.size();
  auto find = [&](std::string_view n) {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  };
  c.id = find("id");
  if (c.id < 0) r.fail("ITEM: ATOMS has no 'id' column");
  const char* sets[][3] = {
      {"x", "y", "z"}, {"xu", "yu", "zu"}, {"xs", "ys", "zs"}, {"xsu", "ysu", "zsu"}};
  for (int s = 0; s < 4 && c.pos[0] < 0; ++s) {
    for (int d = 0; d < 3; ++d) c.pos[d] = find(sets[s][d]);
    if (c.pos[0] < 0 || c.pos[1] < 0 || c.pos[2] < 0)
      c.pos[0] = c.pos[1] = c.pos[2] = -1;
    else
      c.scaled = s >= 2;
  }
  if (c.pos[0] < 0) r.fail("ITEM: ATOMS has no position columns (x y z, xu yu zu or xs ys zs)");
  c.radius = find("radius");
  if (c.radius < 0 && (c.radius = find("diameter")) >= 0) c.diameter = true;
  if (c.radius < 0) r.fail("ITEM: ATOMS has neither a 'radius' nor a 'diameter' column");
  const char* v[] = {"vx", "vy", "vz"};
  const char* w[] = {"omegax", "omegay", "omegaz"};
  for (int d = 0; d < 3; ++d) c.vel[d] = find(v[d]), c.omega[d] = find(w[d]);
  if (c.vel[0] < 0 || c.vel[1] < 0 || c.vel[2] < 0) c.vel[0] = -1;
  if (c.omega[0] < 0 || c.omega[1] < 0 || c.omega[2] < 0) c.omega[0] = -1;
  return c;
}

// Reorders the frame's per-atom arrays by id; throws on a duplicate id.
void sort_by_id(Frame& f, const DumpReader& r) {
  const std::size_t n = f.id.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return f.id[a] < f.id[b]; });
  for (std::size_t k = 1; k < n; ++k)
    if (f.id[order[k]] == f.id[order[k - 1]])
      r.fail("snapshot at TIMESTEP " + std::to_string(static_cast<long long>(f.t)) +
             ": duplicate atom id " + std::to_string(f.id[order[k]]));
  auto permute = [&](std::vector<double>& v, int width) {
    if (v.empty()) return;
    std::vector<double> out(v.size());
    for (std::size_t k = 0; k < n; ++k)
      for (int d = 0; d < width; ++d) out[width * k + d] = v[width * order[k] + d];
    v.swap(out);
  };
  std::vector<int> ids(n);
  for (std::size_t k = 0; k < n; ++k) ids[k] = f.id[order[k]];
  f.id.swap(ids);
  permute(f.pos, 3), permute(f.vel, 3), permute(f.omega, 3), permute(f.radius, 1);
}

}  // namespace

bool looks_like_lammps_dump(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos)
      return line.compare(line.find_first_not_of(" \t\r"), 5, "ITEM:") == 0;
  return false;
}

void read_lammps_dump(const std::string& path, const std::function<void(const Frame&)>& on_frame) {
  std::ifstream in = open_input(path, "LAMMPS dump");
  read_lammps_dump(in, path, on_frame);
}

void read_lammps_dump(std::istream& in, const std::string& path,
                      const std::function<void(const Frame&)>& on_frame) {
  DumpReader r(in, path);
  std::string line;
  bool have_line = r.next(line);
  int frames = 0;
  while (have_line) {
    if (split_ws(line).empty()) {
      have_line = r.next(line);
      continue;
    }
    if (line.rfind("ITEM: TIMESTEP", 0) != 0)
      r.fail("expected 'ITEM: TIMESTEP', got '" + line.substr(0, 60) + "'");
    Frame f;
    std::string body = r.must_next("the timestep");  // split_ws returns views into it
    const auto step = split_ws(body);
    if (step.size() != 1) r.fail("expected one timestep value");
    f.t = static_cast<double>(r.integer(step[0], "TIMESTEP"));

    // Items up to and including ATOMS.
    long long n = -1;
    double lo[3] = {0, 0, 0}, len[3] = {1, 1, 1};
    bool have_box = false, triclinic = false;
    for (;;) {
      line = r.must_next("ITEM: ATOMS");
      if (line.rfind("ITEM:", 0) != 0) continue;  // body of an unknown item
      if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
        body = r.must_next("the number of atoms");
        const auto v = split_ws(body);
        if (v.size() != 1) r.fail("expected one atom count");
        n = r.integer(v[0], "NUMBER OF ATOMS");
        if (n < 0) r.fail("NUMBER OF ATOMS must be >= 0");
        if (n > kMaxAtoms)
          r.fail("NUMBER OF ATOMS " + std::to_string(n) + " is more than the reader supports (" +
                 std::to_string(kMaxAtoms) + ")");
      } else if (line.rfind("ITEM: BOX BOUNDS", 0) == 0) {
        triclinic = line.find("xy") != std::string::npos;
        for (int d = 0; d < 3; ++d) {
          body = r.must_next("a box bound");
          const auto v = split_ws(body);
          if (v.size() < 2) r.fail("expected 'lo hi' box bounds");
          lo[d] = r.number(v[0], "box bound");
          len[d] = r.number(v[1], "box bound") - lo[d];
          if (!std::isfinite(len[d])) r.fail("box bounds: hi - lo is not finite");
        }
        have_box = true;
      } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
        break;
      }
    }
    if (n < 0) r.fail("ITEM: ATOMS before ITEM: NUMBER OF ATOMS");
    const auto names = split_ws(std::string_view(line).substr(11));  // views into `line`
    const Columns c = map_columns(names, r);
    if (c.scaled && (!have_box || triclinic))
      r.fail("scaled coordinates need an orthogonal ITEM: BOX BOUNDS before ITEM: ATOMS");

    // n rows of c.count values. The count is not trusted for memory: reserve at most
    // kReserveAtoms up front, so a huge count in a short file costs nothing.
    const auto reserve = static_cast<std::size_t>(std::min(n, kReserveAtoms));
    f.id.reserve(reserve), f.pos.reserve(3 * reserve), f.radius.reserve(reserve);
    for (long long k = 0; k < n; ++k) {
      const std::string row = r.must_next("an atom row (" + std::to_string(n) + " expected)");
      const auto v = split_ws(row);
      if (v.size() != c.count)
        r.fail("expected " + std::to_string(c.count) + " values in the atom row, got " +
               std::to_string(v.size()));
      const long long id = r.integer(v[c.id], "column 'id'");
      if (id < -2147483647 || id > 2147483647) r.fail("column 'id': out of range");
      f.id.push_back(static_cast<int>(id));
      for (int d = 0; d < 3; ++d) {
        const std::string col = "column '" + std::string(names[c.pos[d]]) + "'";
        const double x = r.number(v[c.pos[d]], col);
        const double p = c.scaled ? lo[d] + x * len[d] : x;
        if (!std::isfinite(p)) r.fail(col + ": scaled by the box, the position is not finite");
        f.pos.push_back(p);
      }
      if (c.vel[0] >= 0)
        for (int d = 0; d < 3; ++d) f.vel.push_back(r.number(v[c.vel[d]], "velocity column"));
      if (c.omega[0] >= 0)
        for (int d = 0; d < 3; ++d)
          f.omega.push_back(r.number(v[c.omega[d]], "angular velocity column"));
      double rad = r.number(v[c.radius], c.diameter ? "column 'diameter'" : "column 'radius'");
      if (c.diameter) rad *= 0.5;
      if (!(rad > 0)) r.fail("radius must be > 0");
      f.radius.push_back(rad);
    }
    sort_by_id(f, r);
    on_frame(f);
    ++frames;
    have_line = r.next(line);
  }
  if (frames == 0) throw InputError(path + ": no snapshots (expected 'ITEM: TIMESTEP')");
}

}  // namespace drumsim
