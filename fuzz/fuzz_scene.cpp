// libFuzzer target: the scene parser and validator. Any input must either parse or throw
// InputError — never crash, hang or trip a sanitizer. The resolved text of a parsed scene must
// parse again to the same text.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "io/scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const drumsim::Scene s = drumsim::parse_scene(text, "fuzz.toml");
    const std::string resolved = drumsim::scene_to_toml(s);
    if (drumsim::scene_to_toml(drumsim::parse_scene(resolved, "fuzz.toml")) != resolved) std::abort();
  } catch (const drumsim::InputError&) {
  }
  return 0;
}
