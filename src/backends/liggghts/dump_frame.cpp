#include "backends/liggghts/dump_frame.h"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace drumsim::liggghts {
namespace {

struct Reader {
  std::ifstream in;
  std::string path, line;
  long line_no = 0;

  bool next() {
    if (!std::getline(in, line)) return false;
    ++line_no;
    return true;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw RunError(path + ":" + std::to_string(line_no) + ": " + what);
  }
  void expect(const char* item) {
    if (!next() || line.rfind(item, 0) != 0) fail(std::string("expected '") + item + "'");
  }
  std::int64_t integer() {
    if (!next()) fail("unexpected end of file");
    std::int64_t v = 0;
    const char* b = line.data();
    const auto [p, ec] = std::from_chars(b, b + line.size(), v);
    if (ec != std::errc()) fail("expected an integer");
    return v;
  }
};

}  // namespace

void read_dump_frames(const std::string& path,
                      const std::function<void(const Frame&, std::int64_t)>& on_frame) {
  Reader r;
  r.path = path;
  r.in.open(path);
  if (!r.in) throw RunError(path + ": cannot open the dump file");
  Frame f;
  std::vector<double> row;
  while (r.next()) {
    if (r.line.empty()) continue;
    if (r.line.rfind("ITEM: TIMESTEP", 0) != 0) r.fail("expected 'ITEM: TIMESTEP'");
    const std::int64_t step = r.integer();
    r.expect("ITEM: NUMBER OF ATOMS");
    const std::int64_t n = r.integer();
    if (n < 0) r.fail("negative atom count");
    r.expect("ITEM: BOX BOUNDS");
    for (int k = 0; k < 3; ++k)
      if (!r.next()) r.fail("unexpected end of file in the box bounds");
    r.expect("ITEM: ATOMS");

    // Column positions by name.
    std::istringstream names(r.line.substr(std::string("ITEM: ATOMS").size()));
    std::vector<std::string> cols;
    for (std::string c; names >> c;) cols.push_back(c);
    auto col = [&](const char* name) {
      for (std::size_t k = 0; k < cols.size(); ++k)
        if (cols[k] == name) return static_cast<int>(k);
      return -1;
    };
    const int c_id = col("id"), c_r = col("radius");
    const int c_x[3] = {col("x"), col("y"), col("z")};
    const int c_v[3] = {col("vx"), col("vy"), col("vz")};
    const int c_w[3] = {col("omegax"), col("omegay"), col("omegaz")};
    if (c_id < 0 || c_x[0] < 0 || c_x[1] < 0 || c_x[2] < 0)
      r.fail("the dump needs the columns id x y z");
    const bool has_v = c_v[0] >= 0 && c_v[1] >= 0 && c_v[2] >= 0;
    const bool has_w = c_w[0] >= 0 && c_w[1] >= 0 && c_w[2] >= 0;

    f.t = static_cast<double>(step);
    f.id.resize(n);
    f.pos.resize(3 * n);
    f.radius.assign(n, 0.0);
    f.vel.assign(has_v ? 3 * n : 0, 0.0);
    f.omega.assign(has_w ? 3 * n : 0, 0.0);
    row.resize(cols.size());
    for (std::int64_t i = 0; i < n; ++i) {
      if (!r.next()) r.fail("the frame ends after " + std::to_string(i) + " of " +
                            std::to_string(n) + " atoms");
      const char* p = r.line.data();
      const char* end = p + r.line.size();
      for (std::size_t k = 0; k < cols.size(); ++k) {
        while (p < end && *p == ' ') ++p;
        const auto [q, ec] = std::from_chars(p, end, row[k]);
        if (ec != std::errc()) r.fail("bad number in column " + cols[k]);
        p = q;
      }
      f.id[i] = static_cast<int>(row[c_id]);
      if (c_r >= 0) f.radius[i] = row[c_r];
      for (int d = 0; d < 3; ++d) {
        f.pos[3 * i + d] = row[c_x[d]];
        if (has_v) f.vel[3 * i + d] = row[c_v[d]];
        if (has_w) f.omega[3 * i + d] = row[c_w[d]];
      }
    }
    on_frame(f, step);
  }
}

}  // namespace drumsim::liggghts
