// The value of a `--set key=value` override as TOML: for scenes (scene_io.cpp) and studies
// (study.cpp) alike.
#pragma once
#include <toml++/toml.h>

#include <string>

namespace drumsim {

// A table {v = value}: the text read as a TOML value (5, 0.3, [0, 1], "x"), or, when it is
// none, the text itself as a string (so `--set spray.center=surface` needs no quotes). An
// unquoted '#' is refused: TOML reads it as a comment, and `drum.rpm=10#x` ran at 10 rpm.
toml::table parse_set_value(const std::string& key, const std::string& value);

}  // namespace drumsim
