// The seeded random fill: a jittered lattice in the lower drum, filled from the bottom up.
//
// Sites of a cubic lattice with spacing 2.2 r_max (solid fraction ~0.39, well below jamming, so
// the bed settles a short distance) are laid out inside the drum, with a random offset of the
// whole lattice; when the tablets do not fit, the first of the lattices 2.1, 2.05 and 2.03 r_max
// apart that holds them. The lowest N sites (ties broken randomly) receive a tablet displaced by
// a random jitter of up to +-0.09 r_max per axis (+-0.04, 0.015, 0.005 on the tighter
// lattices), which keeps every pair apart (gap >= 0.02 r_max). Sizes come from a normal
// distribution when tablets.diameter_std > 0; tablets of different sizes that no lattice holds
// (a lattice is spaced by the largest) are placed by their own sizes instead, by random
// sequential addition with the sizes mixed through the bed, or, when that jams, from the bottom
// up (place_by_size in fill.cpp). Deterministic for a seed:
// the generator is std::mt19937_64 and the distributions are hand-written (portable bits). A drum
// without end walls is refused (the fill reaches its open ends).
#pragma once
#include <cstdint>

#include "core/model.h"
#include "core/scene.h"

namespace drumsim {

// Throws InputError when `count` tablets do not fit into the drum, or it has open ends.
TabletSet make_random_fill(const Scene& scene, int count, std::uint64_t seed);

}  // namespace drumsim
