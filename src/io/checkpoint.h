// Checkpoint files: everything a run needs to continue bit-identically after being stopped.
//
// Layout (little-endian): magic "DRUMCKPT", u32 format version, u64 payload size, payload,
// u64 FNV-1a checksum of the payload. The payload starts with the scene fingerprint (hash of the
// resolved scene text), the backend name, the time step and the State, followed by the
// backend's and each observer's own blobs. Written to a temporary and renamed, so a crash
// leaves the previous checkpoint intact.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/blob.h"
#include "core/model.h"
#include "core/scene.h"

namespace drumsim {

// 2: the DEM backend saves its tablet order. 3: the run's record (scene name, settling) after
// the time step, for the resumed run's summary.json.
inline constexpr std::uint32_t kCheckpointVersion = 3;

struct CheckpointHeader {
  std::uint64_t scene_hash = 0;
  std::string backend;
  double dt = 0;
};

void save_state(BlobWriter& w, const State& s);
void load_state(BlobReader& r, State& s);

void write_checkpoint(const std::string& path, const std::vector<std::uint8_t>& payload);
// Reads and verifies magic, version, size and checksum; InputError with a clear reason.
std::vector<std::uint8_t> read_checkpoint(const std::string& path);

std::uint64_t scene_fingerprint(const std::string& resolved_toml);
// A scene's fingerprint as runs record and compare it: its resolved text without its name (the
// file's stem, which names the run directory and changes no result).
std::uint64_t scene_identity(const Scene& scene);

}  // namespace drumsim
