// The paper's explicit DEM kernel (Yamane et al. 1995): Hertz-Mindlin contacts, analytic drum.
#pragma once
#include <memory>

#include "backends/backend.h"

namespace drumsim {

std::unique_ptr<Backend> make_dem_backend(const BackendOptions& options);

}  // namespace drumsim
