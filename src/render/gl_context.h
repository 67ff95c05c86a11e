// The OSMesa off-screen GL context (llvmpipe, GL 4.5 core; no X server, no GPU, DISPLAY not
// needed) and its framebuffers: a multisampled FBO that frames are drawn into, resolved into the
// client-side RGBA buffer OSMesa renders to. Created once and reused for every frame; resized
// when the image size changes. One context per process at a time, used from one thread.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace drumsim {

class GlContext {
 public:
  // samples: 1 = no multisampling; more is capped at what the driver offers.
  GlContext(int width, int height, int samples);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void resize(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return samples_; }
  std::string describe() const;  // "llvmpipe (...), 4.5 (Core Profile) Mesa ..., 4x MSAA"

  // Binds the frame FBO with the viewport set; draw, then end_frame() returns the pixels as
  // bottom-up RGBA rows (width x height x 4), valid until the next frame.
  void begin_frame();
  const std::uint8_t* end_frame();

 private:
  void make_current();
  void create_targets();
  void destroy_targets();

  struct Handle;
  std::unique_ptr<Handle> ctx_;
  int width_ = 0, height_ = 0, samples_ = 1, max_samples_ = 1;
  std::vector<std::uint8_t> buffer_;  // OSMesa's colour buffer (height x width x 4)
  unsigned fbo_ = 0, color_rb_ = 0, depth_rb_ = 0;
};

}  // namespace drumsim
