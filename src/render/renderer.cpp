#include "render/renderer.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/camera.h"
#include "render/color_map.h"
#include "render/gl_context.h"
#include "render/meshes.h"
#include "render/overlay.h"
#include "render/shaders.h"

namespace drumsim {
namespace {

// Scenery colours (linear 0..1) and opacities.
constexpr float kWallColor[4] = {0.50f, 0.53f, 0.58f, 1.0f};
constexpr float kEndWallColor[4] = {0.27f, 0.29f, 0.33f, 1.0f};
constexpr float kRimColor[4] = {0.78f, 0.80f, 0.84f, 1.0f};
constexpr float kSprayColor[3] = {0.30f, 0.60f, 0.98f};
constexpr float kSprayBeamAlpha = 0.10f, kSprayDiskAlpha = 0.22f, kSprayRimAlpha = 0.85f,
                kSprayArrowAlpha = 0.75f;

// A mesh uploaded to a VAO.
struct GpuMesh {
  GLuint vao = 0, vbo = 0;
  int vertices = 0;
  void upload(const Mesh& m) {
    if (!vao) {
      glGenVertexArrays(1, &vao);
      glGenBuffers(1, &vbo);
    }
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, m.data.size() * sizeof(float), m.data.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                          reinterpret_cast<void*>(3 * sizeof(float)));
    vertices = m.vertices();
  }
  void release() {
    if (vao) glDeleteVertexArrays(1, &vao);
    if (vbo) glDeleteBuffers(1, &vbo);
    vao = vbo = 0;
  }
  void draw() const {
    glBindVertexArray(vao);
    glDrawArrays(GL_TRIANGLES, 0, vertices);
  }
};

// Model matrix taking the unit +z-axis meshes to `origin`, with +z along `axis`, scaled by s.
Mat4 placed(const Vec3& origin, const Vec3& axis, double s) {
  const Vec3 w = normalized(axis);
  const Vec3 helper = std::abs(w.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 u = normalized(cross(helper, w));
  const Vec3 v = cross(w, u);
  Mat4 m = Mat4::identity();
  const Vec3 cols[3] = {u * s, v * s, w * s};
  for (int c = 0; c < 3; ++c) {
    m(0, c) = cols[c].x;
    m(1, c) = cols[c].y;
    m(2, c) = cols[c].z;
  }
  m(0, 3) = origin.x, m(1, 3) = origin.y, m(2, 3) = origin.z;
  return m;
}

Vec3 to_view(const Mat4& view, const Vec3& p, double w) {
  return {view(0, 0) * p.x + view(0, 1) * p.y + view(0, 2) * p.z + view(0, 3) * w,
          view(1, 0) * p.x + view(1, 1) * p.y + view(1, 2) * p.z + view(1, 3) * w,
          view(2, 0) * p.x + view(2, 1) * p.y + view(2, 2) * p.z + view(2, 3) * w};
}

}  // namespace

struct Renderer::Impl {
  GlContext gl;
  GLuint sphere_prog = 0, surface_prog = 0;
  GLuint quad_vao = 0, quad_vbo = 0, inst_vbo = 0;
  GpuMesh wall, back_wall, front_wall, rim_back, rim_front;  // drum, rebuilt on change
  GpuMesh spray_disk, spray_rim, spray_arrow, spray_beam;    // unit size
  RenderDrum drum_built;
  bool drum_valid = false;
  std::vector<float> colors, instances;
  std::vector<int> order;
  std::vector<double> depth;

  Impl(int w, int h, int samples) : gl(w, h, samples) {
    sphere_prog = build_sphere_program();
    surface_prog = build_surface_program();
    // The impostor quad (triangle strip) and the per-tablet instance buffer.
    const float quad[8] = {-1, -1, 1, -1, -1, 1, 1, 1};
    glGenVertexArrays(1, &quad_vao);
    glGenBuffers(1, &quad_vbo);
    glGenBuffers(1, &inst_vbo);
    glBindVertexArray(quad_vao);
    glBindBuffer(GL_ARRAY_BUFFER, quad_vbo);
    glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, inst_vbo);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
    glVertexAttribDivisor(1, 1);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                          reinterpret_cast<void*>(4 * sizeof(float)));
    glVertexAttribDivisor(2, 1);
    spray_disk.upload(disk_mesh(1.0, 0.0, 1.0, 96));
    spray_rim.upload(annulus_mesh(0.93, 128));
    spray_arrow.upload(arrow_mesh(0.02, 0.22, 0.07, 24));
    spray_beam.upload(tube_mesh(64));
  }

  ~Impl() {
    for (GpuMesh* m : {&wall, &back_wall, &front_wall, &rim_back, &rim_front, &spray_disk,
                       &spray_rim, &spray_arrow, &spray_beam})
      m->release();
    glDeleteBuffers(1, &quad_vbo);
    glDeleteBuffers(1, &inst_vbo);
    glDeleteVertexArrays(1, &quad_vao);
    glDeleteProgram(sphere_prog);
    glDeleteProgram(surface_prog);
  }

  void build_drum(const RenderDrum& d) {
    if (drum_valid && d.radius == drum_built.radius && d.half_length == drum_built.half_length)
      return;
    const double R = d.radius, h = d.half_length;
    wall.upload(drum_wall_mesh(R, h, 192));
    back_wall.upload(disk_mesh(R, -h, 1.0, 192));
    front_wall.upload(disk_mesh(R, h, -1.0, 192));
    const double tube = 0.012 * R;
    rim_back.upload(torus_mesh(R + tube, tube, -h, 192, 12));
    rim_front.upload(torus_mesh(R + tube, tube, h, 192, 12));
    drum_built = d;
    drum_valid = true;
  }

  void uniform_matrix(GLuint prog, const char* name, const Mat4& m) {
    const auto f = m.as_float();
    glUniformMatrix4fv(glGetUniformLocation(prog, name), 1, GL_FALSE, f.data());
  }

  void draw_surface(const GpuMesh& mesh, const Mat4& model, const float* rgba, float alpha,
                    bool lit) {
    uniform_matrix(surface_prog, "model", model);
    glUniform4f(glGetUniformLocation(surface_prog, "color"), rgba[0], rgba[1], rgba[2], alpha);
    glUniform1i(glGetUniformLocation(surface_prog, "lit"), lit ? 1 : 0);
    mesh.draw();
  }

  void draw_drum(const RenderInput& in, const Camera& cam) {
    if (!in.drum.enabled) return;
    build_drum(in.drum);
    glUseProgram(surface_prog);
    uniform_matrix(surface_prog, "view", cam.view);
    uniform_matrix(surface_prog, "proj", cam.proj);
    glUniform1i(glGetUniformLocation(surface_prog, "ortho"), cam.orthographic ? 1 : 0);
    // Culling keeps only the inside faces that look at the camera: the near wall drops out.
    glEnable(GL_CULL_FACE);
    const Mat4 id = Mat4::identity();
    draw_surface(wall, id, kWallColor, 1.0f, true);
    if (in.drum.end_walls != EndWalls::kNone) {
      draw_surface(back_wall, id, kEndWallColor, 1.0f, true);
      draw_surface(front_wall, id, kEndWallColor, 1.0f, true);
    }
    draw_surface(rim_back, id, kRimColor, 1.0f, true);
    draw_surface(rim_front, id, kRimColor, 1.0f, true);
    glDisable(GL_CULL_FACE);
  }

  // Draws the tablets in the colours already in `colors`.
  void draw_tablets(const RenderInput& in, const RenderSettings& s, const Camera& cam) {
    const FrameView& f = in.frame;
    if (f.n == 0) return;
    // Front to back, so early depth tests reject most hidden fragments (ties keep index order).
    order.resize(f.n);
    depth.resize(f.n);
    for (int i = 0; i < f.n; ++i) {
      order[i] = i;
      depth[i] = dot(Vec3::load(&f.pos[3 * i]) - cam.eye, cam.forward);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return depth[a] < depth[b]; });
    instances.resize(7 * static_cast<std::size_t>(f.n));
    double mean_r = 0;
    for (int k = 0; k < f.n; ++k) {
      const int i = order[k];
      float* o = &instances[7 * static_cast<std::size_t>(k)];
      for (int k = 0; k < 3; ++k) o[k] = static_cast<float>(f.pos[3 * i + k]);
      o[3] = static_cast<float>(f.radius[i]);
      for (int k = 0; k < 3; ++k) o[4 + k] = colors[3 * i + k];
      mean_r += f.radius[i];
    }
    mean_r /= f.n;
    glUseProgram(sphere_prog);
    uniform_matrix(sphere_prog, "view", cam.view);
    uniform_matrix(sphere_prog, "proj", cam.proj);
    glUniform1i(glGetUniformLocation(sphere_prog, "ortho"), cam.orthographic ? 1 : 0);
    glUniform1f(glGetUniformLocation(sphere_prog, "pixel"),
                static_cast<float>(2.0 / (cam.proj(1, 1) * s.height)));
    const bool spray = in.spray.valid;
    glUniform1i(glGetUniformLocation(sphere_prog, "spray_on"), spray ? 1 : 0);
    if (spray) {
      const Vec3 c = to_view(cam.view, in.spray.center, 1.0);
      const Vec3 d = normalized(to_view(cam.view, in.spray.direction, 0.0));
      glUniform3f(glGetUniformLocation(sphere_prog, "spray_center"), float(c.x), float(c.y),
                  float(c.z));
      glUniform3f(glGetUniformLocation(sphere_prog, "spray_dir"), float(d.x), float(d.y),
                  float(d.z));
      glUniform1f(glGetUniformLocation(sphere_prog, "spray_radius"), float(in.spray.diameter / 2));
      glUniform1f(glGetUniformLocation(sphere_prog, "spray_depth"), float(4 * mean_r));
      glUniform3fv(glGetUniformLocation(sphere_prog, "spray_color"), 1, kSprayColor);
    }
    glBindVertexArray(quad_vao);
    glBindBuffer(GL_ARRAY_BUFFER, inst_vbo);
    glBufferData(GL_ARRAY_BUFFER, instances.size() * sizeof(float), instances.data(),
                 GL_STREAM_DRAW);
    if (gl.samples() > 1) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, f.n);
    glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  }

  void draw_spray_zone(const RenderInput& in, const RenderSettings& s, const Camera& cam) {
    if (!in.spray.valid) return;
    const Vec3 d = normalized(in.spray.direction);
    const double radius = in.spray.diameter / 2;
    glUseProgram(surface_prog);
    uniform_matrix(surface_prog, "view", cam.view);
    uniform_matrix(surface_prog, "proj", cam.proj);
    glUniform1i(glGetUniformLocation(surface_prog, "ortho"), cam.orthographic ? 1 : 0);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    // The spray as a faint column of the circle's diameter from the nozzle side down to the
    // bed, then the circle itself and its rim.
    const double len = 0.6 * (in.drum.radius > 0 ? in.drum.radius : 4 * radius);
    if (s.camera != RenderCamera::kNozzle) {
      Mat4 beam = placed(in.spray.center - d * len, d, radius);
      for (int k = 0; k < 3; ++k) beam(k, 2) *= len / radius;  // stretch along the axis
      draw_surface(spray_beam, beam, kSprayColor, kSprayBeamAlpha, false);
    }
    const Mat4 disk = placed(in.spray.center, d, radius);
    draw_surface(spray_disk, disk, kSprayColor, kSprayDiskAlpha, false);
    draw_surface(spray_rim, disk, kSprayColor, kSprayRimAlpha, false);
    glDepthMask(GL_TRUE);
    // The arrow: from the nozzle side down to the circle (seen end-on from the nozzle: left out).
    if (s.camera != RenderCamera::kNozzle) {
      draw_surface(spray_arrow, placed(in.spray.center - d * len, d, len), kSprayColor,
                   kSprayArrowAlpha, true);
    }
    glDisable(GL_BLEND);
  }
};

Renderer::Renderer(int width, int height, int samples)
    : impl_(std::make_unique<Impl>(width, height, samples)) {}

Renderer::~Renderer() = default;

std::string Renderer::describe() const { return impl_->gl.describe(); }

Image Renderer::render(const RenderInput& in, const RenderSettings& s) {
  Impl& r = *impl_;
  r.gl.resize(s.width, s.height);
  const Camera cam =
      make_camera(s.camera, in.drum, in.spray, static_cast<double>(s.width) / s.height);
  // Colours first: a colour mode without its data fails before any GL work.
  const ColorScale scale = tablet_colors(in, s, r.colors);
  r.gl.begin_frame();
  glClearColor(kBackground.r / 255.0f, kBackground.g / 255.0f, kBackground.b / 255.0f, 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_DITHER);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  r.draw_drum(in, cam);
  r.draw_tablets(in, s, cam);
  r.draw_spray_zone(in, s, cam);
  Image img = image_from_gl_rgba(r.gl.end_frame(), s.width, s.height);
  if (s.overlay) {
    draw_color_bar(img, scale);
    draw_time_label(img, in.frame.t);
  }
  return img;
}

}  // namespace drumsim
