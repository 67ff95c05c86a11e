// The renderer: one OSMesa context (created once, kept for every frame) that turns a
// RenderInput into an Image. Tablets are exact lit spheres (instanced impostors), the drum is
// its wall seen from inside, the end wall and the rims; the spray zone is a translucent disk
// with its rim and an arrow along the spray direction, and it tints the tablets it hits.
//
//   Renderer r(800, 600);
//   Image img = r.render(input, settings);   // settings.width/height may differ per call
//   write_png("frame.png", img);
//
// Deterministic: the same input renders to the same bytes (llvmpipe rasterises in a fixed
// order). Not thread-safe; use one Renderer per thread (in practice, one per process).
#pragma once
#include <memory>
#include <string>

#include "render/image.h"
#include "render/render_input.h"

namespace drumsim {

class Renderer {
 public:
  // samples: multisampling (4 = smooth edges; 1 = none). Throws RunError when OSMesa fails.
  explicit Renderer(int width = 800, int height = 600, int samples = 4);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  Image render(const RenderInput& in, const RenderSettings& s);
  std::string describe() const;  // GL renderer, version, samples

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Colours the background and drum are drawn in (tests look for them).
inline constexpr Rgb8 kBackground{30, 33, 40};

}  // namespace drumsim
