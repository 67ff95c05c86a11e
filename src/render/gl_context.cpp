#include "render/gl_context.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>

#include "core/error.h"

// LeakSanitizer (tools/sanitize.sh): Mesa keeps a few hundred bytes of per-process framebuffer
// bookkeeping from OSMesaMakeCurrent until exit. Not ours to free; suppressed by library name.
// In builds without the sanitizer nothing calls this.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\nleak:libLLVM\n";
}

namespace drumsim {

struct GlContext::Handle {
  OSMesaContext ctx = nullptr;
};

GlContext::GlContext(int width, int height, int samples) : ctx_(std::make_unique<Handle>()) {
  // Ask for 3.3 core; llvmpipe answers with 4.5 core. Depth/stencil live in our FBO.
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  ctx_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx_->ctx) throw RunError("OSMesa: cannot create a GL 3.3 core context");
  width_ = width;
  height_ = height;
  buffer_.assign(4 * static_cast<std::size_t>(width) * height, 0);
  make_current();
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  max_samples_ = std::max(1, static_cast<int>(max_samples));
  samples_ = std::clamp(samples, 1, max_samples_);
  create_targets();
}

GlContext::~GlContext() {
  if (ctx_ && ctx_->ctx) {
    make_current();
    destroy_targets();
    OSMesaDestroyContext(ctx_->ctx);
  }
}

void GlContext::make_current() {
  if (!OSMesaMakeCurrent(ctx_->ctx, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
    throw RunError("OSMesa: cannot make the context current");
}

void GlContext::create_targets() {
  glGenFramebuffers(1, &fbo_);
  glGenRenderbuffers(1, &color_rb_);
  glGenRenderbuffers(1, &depth_rb_);
  glBindRenderbuffer(GL_RENDERBUFFER, color_rb_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_ > 1 ? samples_ : 0, GL_RGBA8, width_,
                                   height_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_ > 1 ? samples_ : 0,
                                   GL_DEPTH_COMPONENT24, width_, height_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RunError("OSMesa: incomplete framebuffer at " + std::to_string(width_) + "x" +
                   std::to_string(height_) + " with " + std::to_string(samples_) + " samples");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void GlContext::destroy_targets() {
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (color_rb_) glDeleteRenderbuffers(1, &color_rb_);
  if (depth_rb_) glDeleteRenderbuffers(1, &depth_rb_);
  fbo_ = color_rb_ = depth_rb_ = 0;
}

void GlContext::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  destroy_targets();
  width_ = width;
  height_ = height;
  buffer_.assign(4 * static_cast<std::size_t>(width) * height, 0);
  make_current();
  create_targets();
}

std::string GlContext::describe() const {
  auto str = [](GLenum e) {
    const auto* s = reinterpret_cast<const char*>(glGetString(e));
    return std::string(s ? s : "?");
  };
  return str(GL_RENDERER) + ", GL " + str(GL_VERSION) + ", " + std::to_string(samples_) + "x MSAA";
}

void GlContext::begin_frame() {
  make_current();
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
}

const std::uint8_t* GlContext::end_frame() {
  // Resolve the multisampled FBO into OSMesa's buffer (the default framebuffer).
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glFinish();
  if (glGetError() != GL_NO_ERROR) throw RunError("OpenGL error while rendering a frame");
  return buffer_.data();
}

}  // namespace drumsim
