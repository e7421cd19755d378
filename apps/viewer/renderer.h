// OpenGL 3.3 core drawing for the viewer: shaded capsule skeletons (a
// cylinder per bone, a sphere per joint), a ground with a metre grid that
// fades with distance, blob shadows, markers. Instanced: one draw call per
// shape for any number of characters. Everything GL lives here.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "fatgraph/core/transform.h"
#include "fatgraph/runtime/asset.h"
#include "view_math.h"

namespace fg::viewer {

class Renderer {
 public:
  Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  ~Renderer();

  // Compiles the shaders and builds the meshes; needs a current GL 3.3
  // context. False with `error` set on failure.
  bool init(std::string& error);

  void begin(int width, int height, const Mat4& view, const Mat4& projection);
  // A character: bones between each joint and its parent, joints as balls,
  // a blob shadow under the root. `scale` is the character's height (m).
  void add_skeleton(const rt::Asset& asset, std::span<const Transform> world, Vec3 colour,
                    float scale);
  // The same for any skeleton (author mode draws the clips' own).
  void add_skeleton(const Skeleton& skeleton, std::span<const Transform> world, Vec3 colour,
                    float scale);
  void add_sphere(Vec3 centre, float radius, Vec3 colour);
  void add_shadow(Vec3 centre, float radius);
  // Draws the ground around `centre`, then everything added since begin().
  void finish(Vec3 centre);

 private:
  struct Instance {
    float model[16];
    float colour[3];
  };
  struct Mesh {
    unsigned vao = 0, vbo = 0, ibo = 0, instances = 0;
    int indices = 0;
  };
  void build_mesh(Mesh& mesh, const std::vector<float>& vertices,
                  const std::vector<unsigned>& indices);
  void draw(Mesh& mesh, const std::vector<Instance>& instances);

  unsigned lit_ = 0, ground_ = 0, shadow_ = 0;
  Mesh cylinder_, sphere_, quad_;
  std::vector<Instance> bones_, balls_, shadows_;
  Mat4 view_projection_ = Mat4::identity();
};

}  // namespace fg::viewer
