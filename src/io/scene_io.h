// Reading, validating and writing scene files (TOML). Errors name file:line and key.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "core/scene.h"

namespace drumsim {

// Parses and validates a scene file; `overrides` are "key.path=value" strings (--set) applied
// on top of the file. Throws InputError naming file, line and key.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// Same, from text; `origin` names the text in messages and sets scene.name/paths.
Scene parse_scene(std::string_view text, const std::string& origin,
                  const std::vector<std::string>& overrides = {});

// The resolved scene as TOML: every key with its value, defaults filled in. Round-trips.
std::string scene_to_toml(const Scene& scene);
// The name of the scene a scene_to_toml() file was written for (its first line), or "" when the
// file is not one. (load_scene names a scene by its file: "scene.resolved".)
std::string resolved_scene_name(const std::string& path);

// Text helpers shared by the scene and study parsers.
std::size_t edit_distance(const std::string& a, const std::string& b);
// Shortest text that reads back as the same double, always a TOML float ("1.0", "2.5e-05").
std::string format_toml_double(double v);
// s as a TOML basic string: quoted, with quotes, backslashes and control characters escaped.
std::string toml_quote(const std::string& s);

// Markdown reference of every key (docs/scene-format.md is generated from this).
std::string scene_schema_markdown();

}  // namespace drumsim
