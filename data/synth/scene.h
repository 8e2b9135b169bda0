#pragma once
// Procedural indoor scenes for the synthetic generator (design.md §4.3): a room (floor, ceiling,
// walls with procedural textures), furniture-like boxes and cylinders along the walls, small
// salient objects in distinct colours on their tops and on the floor, and a few point lights.
// World frame: y up, floor at y = 0, the room spans [0, size.x] x [0, size.y] x [0, size.z].

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace egom2p::data::synth {

enum class Texture : uint8_t { kSolid, kChecker, kPlanks, kTiles, kStripes, kNoise };

struct Material {
  Eigen::Vector3f albedo{0.7f, 0.7f, 0.7f};   // linear RGB
  Eigen::Vector3f albedo2{0.5f, 0.5f, 0.5f};  // second colour of the pattern
  Texture texture = Texture::kSolid;
  float scale = 1.0f;                                      // pattern period, metres
  uint32_t seed = 0;                                       // per-surface variation of the pattern
  Eigen::Vector3f shade(const Eigen::Vector2f& uv) const;  // albedo at surface coordinates
};

enum class Shape : uint8_t { kRoom, kBox, kCylinder, kSphere };

struct Object {
  Shape shape = Shape::kBox;
  Eigen::Vector3f center = Eigen::Vector3f::Zero();  // box/sphere centre; cylinder: base centre
  Eigen::Vector3f half = Eigen::Vector3f::Ones();    // box half extents; cylinder (r, h, r); sphere (r, r, r)
  float yaw = 0;                                     // box rotation about y, radians
  Material material;
  bool salient = false;  // a small, distinctly coloured object that gaze fixates
  std::string name;
};

struct Light {
  Eigen::Vector3f position;
  float intensity = 1;
};

struct Hit {
  float t = 0;  // ray parameter: with a camera ray of unit optical-axis component, the z-depth
  int32_t object = -1;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  Eigen::Vector2f uv = Eigen::Vector2f::Zero();  // surface coordinates, metres
  int face = 0;                                  // room: 0 floor, 1 ceiling, 2..5 walls
};

struct Scene {
  Eigen::Vector3f size{5, 2.7f, 5};
  std::vector<Object> objects;       // objects[0] is the room
  std::vector<Material> room_faces;  // floor, ceiling, 4 walls
  std::vector<Light> lights;
  float ambient = 0.25f;
  float walk_margin = 1.5f;  // the walkable area keeps this far from the walls (furniture: < 1.3 m)

  /// Nearest intersection with t in (t_min, t_max); object -1 when none.
  Hit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_min = 1e-4f,
                float t_max = 1e9f) const;
  /// Lit linear colour of a hit seen along `dir`.
  Eigen::Vector3f shade(const Hit& hit, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) const;
  std::vector<int32_t> salient_objects() const;
};

/// Linear RGB of hue, saturation and value, each in [0, 1].
Eigen::Vector3f hsv(float h, float s, float v);

/// A varied room from a seed: size, textures and colours, 4-8 pieces of furniture along the
/// walls, 5-9 salient objects (half-sizes 6-13 cm times `salient_scale`), 2-3 lights.
Scene generate_scene(uint64_t seed, double salient_scale = 1);

}  // namespace egom2p::data::synth
