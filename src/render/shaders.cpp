#include "render/shaders.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

#include "core/error.h"

namespace drumsim {
namespace {

// Shared lighting, in view space (v = direction to the eye).
constexpr const char* kLighting = R"(
vec3 shade(vec3 base, vec3 n, vec3 v, float spec_amount, float ambient) {
  const vec3 key = normalize(vec3(-0.45, 0.65, 0.62));
  const vec3 fill = normalize(vec3(0.6, -0.2, 0.75));
  float kd = max(dot(n, key), 0.0);
  float fd = max(dot(n, fill), 0.0);
  vec3 h = normalize(key + v);
  float sp = pow(max(dot(n, h), 0.0), 48.0) * spec_amount;
  vec3 c = base * (ambient + 0.70 * kd + 0.18 * fd) + vec3(sp);
  return min(c, vec3(1.0));
}
)";

constexpr const char* kSphereVertex = R"(#version 330 core
layout(location = 0) in vec2 corner;         // quad corner in [-1, 1]^2
layout(location = 1) in vec4 center_radius;  // per tablet: world centre [m], radius [m]
layout(location = 2) in vec3 color;          // per tablet
uniform mat4 view;
uniform mat4 proj;
uniform bool ortho;
uniform float pixel;  // view-space size of one pixel (ortho) or per unit depth (perspective)
out vec3 v_pos;
flat out vec3 v_center;
flat out float v_radius;
flat out vec3 v_color;
void main() {
  vec3 c = (view * vec4(center_radius.xyz, 1.0)).xyz;
  float r = center_radius.w;
  // The quad lies at the sphere's front (z = c.z + r), so its depth is never behind the true
  // depth: the fragment shader only pushes depth back, and conservative depth keeps the early
  // depth test. It bounds the silhouette exactly (plus 1.5 pixels for the smoothed edge): r in
  // an orthographic view; in a perspective one the tangent lines from the eye, per axis.
  float zf = c.z + r;
  if (ortho) {
    vec2 s = vec2(r + 1.5 * pixel);
    v_pos = vec3(c.xy + corner * s, zf);
  } else {
    float b = max(-c.z, 1.001 * r);  // depth of the centre
    float den = b * b - r * r;
    vec2 lo, hi;
    for (int k = 0; k < 2; ++k) {
      float a = c[k];
      float root = r * sqrt(max(a * a + den, 0.0));
      lo[k] = (a * b - root) / den;  // tangent slopes x / depth
      hi[k] = (a * b + root) / den;
    }
    vec2 m = mix(lo, hi, corner * 0.5 + 0.5) + corner * 1.5 * pixel;
    float depth = max(-zf, 1e-6);
    v_pos = vec3(m * depth, -depth);
  }
  v_center = c;
  v_radius = r;
  v_color = color;
  gl_Position = proj * vec4(v_pos, 1.0);
}
)";

constexpr const char* kSphereFragment = R"(#version 330 core
#extension GL_ARB_conservative_depth : enable
layout(depth_greater) out float gl_FragDepth;
in vec3 v_pos;
flat in vec3 v_center;
flat in float v_radius;
flat in vec3 v_color;
uniform mat4 proj;
uniform bool ortho;
uniform float pixel;
uniform bool spray_on;
uniform vec3 spray_center;  // view space
uniform vec3 spray_dir;     // view space, unit, nozzle -> bed
uniform float spray_radius;
uniform float spray_depth;  // tint reaches this far below the spray plane [m]
uniform vec3 spray_color;
out vec4 frag;
%LIGHTING%
void main() {
  // Ray through this fragment: from the eye (perspective) or parallel to -z (orthographic).
  vec3 ro = ortho ? vec3(v_pos.xy, v_center.z + 4.0 * v_radius) : vec3(0.0);
  vec3 rd = ortho ? vec3(0.0, 0.0, -1.0) : normalize(v_pos);
  // Closest approach first, then the hit (no cancellation between large numbers).
  float t0 = dot(v_center - ro, rd);
  vec3 q = ro + t0 * rd - v_center;
  float miss = length(q) - v_radius;  // > 0 outside the silhouette
  float px = ortho ? pixel : pixel * max(t0, 0.0);
  float coverage = clamp(0.5 - miss / px, 0.0, 1.0);
  if (coverage <= 0.0) discard;
  float h = max(v_radius * v_radius - dot(q, q), 0.0);
  vec3 p = ro + (t0 - sqrt(h)) * rd;
  vec3 n = normalize(p - v_center);
  vec4 clip = proj * vec4(p, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
  vec3 base = v_color;
  // Spray zone: a light cylinder along the spray direction, on what faces the nozzle.
  if (spray_on) {
    vec3 rel = p - spray_center;
    float along = dot(rel, spray_dir);
    float perp = length(rel - along * spray_dir);
    float facing = dot(n, -spray_dir);
    float inside = 1.0 - smoothstep(spray_radius - 0.0003, spray_radius, perp);
    float w = inside * step(along, spray_depth) * clamp(facing * 2.0, 0.0, 1.0);
    base = mix(base, spray_color, 0.55 * w);
  }
  frag = vec4(shade(base, n, -rd, 0.35, 0.22), coverage);
}
)";

constexpr const char* kSurfaceVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 model;
uniform mat4 view;
uniform mat4 proj;
out vec3 v_pos;
out vec3 v_normal;
void main() {
  vec4 p = view * model * vec4(position, 1.0);
  v_pos = p.xyz;
  v_normal = mat3(view * model) * normal;  // model and view are rotations + uniform scale
  gl_Position = proj * p;
}
)";

constexpr const char* kSurfaceFragment = R"(#version 330 core
in vec3 v_pos;
in vec3 v_normal;
uniform vec4 color;  // rgb, opacity
uniform bool ortho;
uniform bool lit;
out vec4 frag;
%LIGHTING%
void main() {
  vec3 n = normalize(v_normal);
  vec3 v = ortho ? vec3(0.0, 0.0, 1.0) : normalize(-v_pos);
  if (!gl_FrontFacing) n = -n;
  frag = vec4(lit ? shade(color.rgb, n, v, 0.12, 0.45) : color.rgb, color.a);
}
)";

std::string with_lighting(const char* src) {
  std::string s = src;
  const std::string key = "%LIGHTING%";
  s.replace(s.find(key), key.size(), kLighting);
  return s;
}

GLuint compile(GLenum type, const std::string& src, const char* what) {
  const GLuint sh = glCreateShader(type);
  const char* p = src.c_str();
  glShaderSource(sh, 1, &p, nullptr);
  glCompileShader(sh);
  GLint ok = 0;
  glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(sh, sizeof log, nullptr, log);
    glDeleteShader(sh);
    throw RunError(std::string("internal: ") + what + " shader: " + log);
  }
  return sh;
}

GLuint link(const std::string& vs, const std::string& fs, const char* what) {
  const GLuint v = compile(GL_VERTEX_SHADER, vs, what);
  const GLuint f = compile(GL_FRAGMENT_SHADER, fs, what);
  const GLuint prog = glCreateProgram();
  glAttachShader(prog, v);
  glAttachShader(prog, f);
  glLinkProgram(prog);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(prog, sizeof log, nullptr, log);
    glDeleteProgram(prog);
    throw RunError(std::string("internal: ") + what + " program: " + log);
  }
  return prog;
}

}  // namespace

unsigned build_sphere_program() {
  return link(kSphereVertex, with_lighting(kSphereFragment), "sphere");
}

unsigned build_surface_program() {
  return link(kSurfaceVertex, with_lighting(kSurfaceFragment), "surface");
}

}  // namespace drumsim
