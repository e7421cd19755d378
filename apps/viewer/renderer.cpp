#define GL_GLEXT_PROTOTYPES 1
#include "renderer.h"

#include <GL/glcorearb.h>

#include <cmath>

namespace fg::viewer {

namespace {

const char* kLitVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in mat4 model;
layout(location = 6) in vec3 colour;
uniform mat4 view_projection;
out vec3 v_normal;
out vec3 v_colour;
out vec3 v_world;
void main() {
  vec4 world = model * vec4(position, 1.0);
  v_world = world.xyz;
  v_normal = normalize(mat3(model) * normal);
  v_colour = colour;
  gl_Position = view_projection * world;
}
)";

const char* kLitFragment = R"(#version 330 core
in vec3 v_normal;
in vec3 v_colour;
in vec3 v_world;
out vec4 colour;
void main() {
  vec3 light = normalize(vec3(0.4, 0.9, 0.3));
  vec3 n = normalize(v_normal);
  float diffuse = max(dot(n, light), 0.0);
  float rim = pow(1.0 - abs(n.y), 2.0) * 0.15;
  colour = vec4(v_colour * (0.35 + 0.65 * diffuse) + rim, 1.0);
}
)";

const char* kGroundVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 view_projection;
uniform vec3 centre;
out vec3 v_world;
void main() {
  v_world = vec3(centre.x + position.x * 60.0, 0.0, centre.z + position.z * 60.0);
  gl_Position = view_projection * vec4(v_world, 1.0);
}
)";

const char* kGroundFragment = R"(#version 330 core
in vec3 v_world;
uniform vec3 centre;
out vec4 colour;
float line(float x, float width) {
  float d = abs(fract(x + 0.5) - 0.5) / fwidth(x);
  return 1.0 - clamp(d / width, 0.0, 1.0);
}
void main() {
  float metre = max(line(v_world.x, 1.0), line(v_world.z, 1.0));
  float five = max(line(v_world.x / 5.0, 1.5), line(v_world.z / 5.0, 1.5));
  float fade = clamp(1.0 - length(v_world.xz - centre.xz) / 40.0, 0.0, 1.0);
  vec3 base = vec3(0.78, 0.80, 0.77);
  vec3 c = mix(base, vec3(0.55, 0.58, 0.55), max(metre * 0.6, five) * fade);
  colour = vec4(mix(vec3(0.86, 0.89, 0.93), c, 0.3 + 0.7 * fade), 1.0);
}
)";

const char* kShadowVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 2) in mat4 model;
uniform mat4 view_projection;
out vec2 v_local;
void main() {
  v_local = position.xz;
  gl_Position = view_projection * model * vec4(position, 1.0);
}
)";

const char* kShadowFragment = R"(#version 330 core
in vec2 v_local;
out vec4 colour;
void main() {
  float r = length(v_local);
  colour = vec4(0.0, 0.0, 0.0, 0.35 * (1.0 - smoothstep(0.4, 1.0, r)));
}
)";

unsigned compile(GLenum type, const char* source, std::string& error) {
  const unsigned s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    error = std::string("shader: ") + log;
  }
  return s;
}

unsigned program(const char* vs, const char* fs, std::string& error) {
  const unsigned p = glCreateProgram();
  const unsigned v = compile(GL_VERTEX_SHADER, vs, error);
  const unsigned f = compile(GL_FRAGMENT_SHADER, fs, error);
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok && error.empty()) error = "shader program does not link";
  return p;
}

constexpr float kPi = 3.14159265f;

}  // namespace

Renderer::~Renderer() {
  for (Mesh* m : {&cylinder_, &sphere_, &quad_}) {
    if (m->vao) glDeleteVertexArrays(1, &m->vao);
    if (m->vbo) glDeleteBuffers(1, &m->vbo);
    if (m->ibo) glDeleteBuffers(1, &m->ibo);
    if (m->instances) glDeleteBuffers(1, &m->instances);
  }
  for (unsigned p : {lit_, ground_, shadow_})
    if (p) glDeleteProgram(p);
}

void Renderer::build_mesh(Mesh& mesh, const std::vector<float>& vertices,
                          const std::vector<unsigned>& indices) {
  glGenVertexArrays(1, &mesh.vao);
  glBindVertexArray(mesh.vao);
  glGenBuffers(1, &mesh.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, mesh.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
               vertices.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glGenBuffers(1, &mesh.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(unsigned)),
               indices.data(), GL_STATIC_DRAW);
  mesh.indices = static_cast<int>(indices.size());
  glGenBuffers(1, &mesh.instances);
  glBindBuffer(GL_ARRAY_BUFFER, mesh.instances);
  for (int c = 0; c < 4; ++c) {
    glEnableVertexAttribArray(static_cast<GLuint>(2 + c));
    glVertexAttribPointer(static_cast<GLuint>(2 + c), 4, GL_FLOAT, GL_FALSE, sizeof(Instance),
                          reinterpret_cast<void*>(static_cast<std::size_t>(c) * 4 * sizeof(float)));
    glVertexAttribDivisor(static_cast<GLuint>(2 + c), 1);
  }
  glEnableVertexAttribArray(6);
  glVertexAttribPointer(6, 3, GL_FLOAT, GL_FALSE, sizeof(Instance),
                        reinterpret_cast<void*>(16 * sizeof(float)));
  glVertexAttribDivisor(6, 1);
  glBindVertexArray(0);
}

bool Renderer::init(std::string& error) {
  lit_ = program(kLitVertex, kLitFragment, error);
  ground_ = program(kGroundVertex, kGroundFragment, error);
  shadow_ = program(kShadowVertex, kShadowFragment, error);
  if (!error.empty()) return false;
  // Cylinder: radius 1 about +Y from y = 0 to 1, 16 sides.
  std::vector<float> v;
  std::vector<unsigned> idx;
  constexpr int kSides = 16;
  for (int i = 0; i <= kSides; ++i) {
    const float a = 2.0f * kPi * static_cast<float>(i) / kSides;
    for (float y : {0.0f, 1.0f})
      v.insert(v.end(), {std::cos(a), y, std::sin(a), std::cos(a), 0.0f, std::sin(a)});
  }
  for (unsigned i = 0; i < kSides; ++i) {
    const unsigned a = 2 * i;
    idx.insert(idx.end(), {a, a + 1, a + 2, a + 1, a + 3, a + 2});
  }
  build_mesh(cylinder_, v, idx);
  // Sphere: radius 1, 12 x 16.
  v.clear();
  idx.clear();
  constexpr int kRings = 12;
  for (int r = 0; r <= kRings; ++r) {
    const float p = kPi * static_cast<float>(r) / kRings;
    for (int i = 0; i <= kSides; ++i) {
      const float a = 2.0f * kPi * static_cast<float>(i) / kSides;
      const float x = std::sin(p) * std::cos(a), y = std::cos(p), z = std::sin(p) * std::sin(a);
      v.insert(v.end(), {x, y, z, x, y, z});
    }
  }
  for (unsigned r = 0; r < kRings; ++r)
    for (unsigned i = 0; i < kSides; ++i) {
      const unsigned a = r * (kSides + 1) + i, b = a + kSides + 1;
      idx.insert(idx.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  build_mesh(sphere_, v, idx);
  // Quad in the XZ plane, [-1, 1]^2.
  build_mesh(quad_, {-1, 0, -1, 0, 1, 0, 1, 0, -1, 0, 1, 0, 1, 0, 1, 0, 1, 0, -1, 0, 1, 0, 1, 0},
             {0, 2, 1, 0, 3, 2});
  return true;
}

void Renderer::begin(int width, int height, const Mat4& view, const Mat4& projection) {
  view_projection_ = projection * view;
  bones_.clear();
  balls_.clear();
  shadows_.clear();
  glViewport(0, 0, width, height);
  glClearColor(0.86f, 0.89f, 0.93f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void Renderer::add_skeleton(const rt::Asset& asset, std::span<const Transform> world, Vec3 colour,
                            float scale) {
  add_skeleton(asset.skeleton(), world, colour, scale);
}

void Renderer::add_skeleton(const Skeleton& s, std::span<const Transform> world, Vec3 colour,
                            float scale) {
  const float bone = 0.022f * scale, joint = 0.03f * scale;
  for (std::size_t j = 0; j < world.size(); ++j) {
    add_sphere(world[j].translation, joint, colour * 0.8f);
    const int p = s.parents[j];
    if (p < 0) continue;
    const Vec3 a = world[static_cast<std::size_t>(p)].translation, b = world[j].translation;
    const float len = length(b - a);
    if (len < 1e-4f) continue;
    Instance in;
    const Mat4 m = transform(a, rotation_from_y((b - a) * (1.0f / len)), {bone, len, bone});
    std::copy(m.m.begin(), m.m.end(), in.model);
    in.colour[0] = colour.x;
    in.colour[1] = colour.y;
    in.colour[2] = colour.z;
    bones_.push_back(in);
  }
  // End sites (hands, feet, head tips) as short bones too.
  for (const EndSite& e : s.end_sites) {
    const Transform& t = world[static_cast<std::size_t>(e.joint)];
    const Vec3 b = t.translation + rotate(t.rotation, e.offset);
    const float len = length(b - t.translation);
    if (len < 1e-4f) continue;
    Instance in;
    const Mat4 m = transform(t.translation, rotation_from_y((b - t.translation) * (1.0f / len)),
                             {bone, len, bone});
    std::copy(m.m.begin(), m.m.end(), in.model);
    in.colour[0] = colour.x;
    in.colour[1] = colour.y;
    in.colour[2] = colour.z;
    bones_.push_back(in);
  }
  add_shadow({world[0].translation.x, 0.0f, world[0].translation.z}, 0.25f * scale);
}

void Renderer::add_sphere(Vec3 centre, float radius, Vec3 colour) {
  Instance in;
  const Mat4 m = transform(centre, Quat{}, {radius, radius, radius});
  std::copy(m.m.begin(), m.m.end(), in.model);
  in.colour[0] = colour.x;
  in.colour[1] = colour.y;
  in.colour[2] = colour.z;
  balls_.push_back(in);
}

void Renderer::add_shadow(Vec3 centre, float radius) {
  Instance in;
  const Mat4 m = transform({centre.x, 0.003f, centre.z}, Quat{}, {radius, 1.0f, radius});
  std::copy(m.m.begin(), m.m.end(), in.model);
  shadows_.push_back(in);
}

void Renderer::draw(Mesh& mesh, const std::vector<Instance>& instances) {
  if (instances.empty()) return;
  glBindVertexArray(mesh.vao);
  glBindBuffer(GL_ARRAY_BUFFER, mesh.instances);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances.size() * sizeof(Instance)),
               instances.data(), GL_STREAM_DRAW);
  glDrawElementsInstanced(GL_TRIANGLES, mesh.indices, GL_UNSIGNED_INT, nullptr,
                          static_cast<GLsizei>(instances.size()));
}

void Renderer::finish(Vec3 centre) {
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUseProgram(ground_);
  glUniformMatrix4fv(glGetUniformLocation(ground_, "view_projection"), 1, GL_FALSE,
                     view_projection_.m.data());
  glUniform3f(glGetUniformLocation(ground_, "centre"), centre.x, 0.0f, centre.z);
  glBindVertexArray(quad_.vao);
  glDrawElements(GL_TRIANGLES, quad_.indices, GL_UNSIGNED_INT, nullptr);
  // Shadows on the ground, blended, without writing depth.
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  glUseProgram(shadow_);
  glUniformMatrix4fv(glGetUniformLocation(shadow_, "view_projection"), 1, GL_FALSE,
                     view_projection_.m.data());
  draw(quad_, shadows_);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glUseProgram(lit_);
  glUniformMatrix4fv(glGetUniformLocation(lit_, "view_projection"), 1, GL_FALSE,
                     view_projection_.m.data());
  draw(cylinder_, bones_);
  draw(sphere_, balls_);
  glBindVertexArray(0);
}

}  // namespace fg::viewer
