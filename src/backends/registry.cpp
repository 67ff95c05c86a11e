#include <string>

#include "backends/backend.h"
#include "backends/dem/dem_backend.h"
#include "backends/liggghts/liggghts_backend.h"
#include "core/error.h"
#ifdef DRUMSIM_HAVE_BULLET
#include "backends/bullet/bullet_backend.h"
#endif

namespace drumsim {

namespace {
// Explicit table of backends, guarded by build options (no static-initialiser registration).
struct Entry {
  const char* name;
  std::unique_ptr<Backend> (*make)(const BackendOptions&);
  std::string (*missing)();  // why it cannot run on this machine ("" if it can); null: always can
};
constexpr Entry kBackends[] = {
    {"dem", [](const BackendOptions& o) -> std::unique_ptr<Backend> { return make_dem_backend(o); },
     nullptr},
#ifdef DRUMSIM_HAVE_BULLET
    {"bullet",
     [](const BackendOptions& o) -> std::unique_ptr<Backend> { return make_bullet_backend(o); },
     nullptr},
#endif
    {"liggghts",
     [](const BackendOptions& o) -> std::unique_ptr<Backend> { return make_liggghts_backend(o); },
     liggghts_missing},
};
}  // namespace

std::vector<std::string> backend_names() {
  std::vector<std::string> names;
  for (const Entry& e : kBackends) names.emplace_back(e.name);
  return names;
}

std::string backend_unavailable(std::string_view name) {
  for (const Entry& e : kBackends)
    if (name == e.name) return e.missing ? e.missing() : "";
  return "not built into this drumsim";
}

std::unique_ptr<Backend> make_backend(std::string_view name, const BackendOptions& options) {
  for (const Entry& e : kBackends)
    if (name == e.name) return e.make(options);
  std::string known;
  for (const Entry& e : kBackends) known += std::string(known.empty() ? "" : ", ") + e.name;
  throw InputError("unknown backend '" + std::string(name) + "' (available: " + known + ")");
}

}  // namespace drumsim
