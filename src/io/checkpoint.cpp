#include "io/checkpoint.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/scene_io.h"

namespace drumsim {

namespace {
constexpr char kMagic[8] = {'D', 'R', 'U', 'M', 'C', 'K', 'P', 'T'};
}

void save_state(BlobWriter& w, const State& s) {
  w.put(s.n);
  w.put(s.time);
  w.put(s.step);
  w.put(s.drum_angle);
  w.put_vector(s.id);
  w.put_vector(s.pos);
  w.put_vector(s.vel);
  w.put_vector(s.omega);
  w.put_vector(s.quat);
}

void load_state(BlobReader& r, State& s) {
  s.n = r.get<int>();
  s.time = r.get<double>();
  s.step = r.get<std::int64_t>();
  s.drum_angle = r.get<double>();
  r.get_vector(s.id);
  r.get_vector(s.pos);
  r.get_vector(s.vel);
  r.get_vector(s.omega);
  r.get_vector(s.quat);
  const std::size_t n = static_cast<std::size_t>(s.n);
  if (s.id.size() != n || s.pos.size() != 3 * n || s.vel.size() != 3 * n ||
      s.omega.size() != 3 * n || s.quat.size() != 4 * n)
    throw InputError("checkpoint: inconsistent state arrays");
}

void write_checkpoint(const std::string& path, const std::vector<std::uint8_t>& payload) {
  BlobWriter w;
  for (char c : kMagic) w.put(c);
  w.put(kCheckpointVersion);
  w.put<std::uint64_t>(payload.size());
  AtomicFile f(path);
  f.write(std::string(w.bytes().begin(), w.bytes().end()));
  f.write(std::string(payload.begin(), payload.end()));
  const std::uint64_t sum = fnv1a(payload.data(), payload.size());
  f.write(std::string(reinterpret_cast<const char*>(&sum), sizeof sum));
  f.commit();
}

std::vector<std::uint8_t> read_checkpoint(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": is a directory; expected the run's checkpoint");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path + ": no checkpoint: the run stopped before its first one, or ran with "
                            "a backend that cannot checkpoint (bullet, liggghts)");
  const std::vector<std::uint8_t> all((std::istreambuf_iterator<char>(in)),
                                      std::istreambuf_iterator<char>());
  const std::size_t head = sizeof kMagic + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  if (all.size() < head || std::memcmp(all.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(path + ": not a drumsim checkpoint");
  BlobReader r(all.data() + sizeof kMagic, all.size() - sizeof kMagic, path);
  const auto version = r.get<std::uint32_t>();
  if (version != kCheckpointVersion)
    throw InputError(path + ": checkpoint format version " + std::to_string(version) +
                     ", this drumsim reads version " + std::to_string(kCheckpointVersion));
  const auto size = r.get<std::uint64_t>();
  if (all.size() != head + size + sizeof(std::uint64_t))
    throw InputError(path + ": truncated checkpoint (" + std::to_string(all.size()) +
                     " bytes, expected " + std::to_string(head + size + 8) + ")");
  std::vector<std::uint8_t> payload(all.begin() + head, all.begin() + head + size);
  std::uint64_t sum;
  std::memcpy(&sum, all.data() + head + size, sizeof sum);
  if (sum != fnv1a(payload.data(), payload.size()))
    throw InputError(path + ": checkpoint checksum mismatch (corrupted file)");
  return payload;
}

std::uint64_t scene_fingerprint(const std::string& text) {
  return fnv1a(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

std::uint64_t scene_identity(const Scene& scene) {
  Scene anonymous = scene;
  anonymous.name.clear();
  return scene_fingerprint(scene_to_toml(anonymous));
}

}  // namespace drumsim
