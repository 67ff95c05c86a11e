#pragma once

namespace drumsim {

// The program's version and the git commit it was built from, e.g. "0.1.0 (git 33c79c6a1b2c)"
// (+dirty: built with uncommitted changes). Printed by `drumsim --version` and recorded in every
// run's summary.json (a study's runs too) and in compare.json / compare.md, so a figure can be
// traced to the code that made it.
const char* version();

}  // namespace drumsim
