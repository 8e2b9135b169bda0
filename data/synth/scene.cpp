#include "data/synth/scene.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace egom2p::data::synth {
namespace {

// Integer hash -> [0, 1): deterministic pattern noise without tables.
float hash01(int32_t x, int32_t y, uint32_t seed) {
  uint32_t h = static_cast<uint32_t>(x) * 374761393u + static_cast<uint32_t>(y) * 668265263u + seed * 2246822519u;
  h = (h ^ (h >> 13)) * 1274126177u;
  return static_cast<float>((h ^ (h >> 16)) & 0xFFFFFF) / 16777216.0f;
}

float value_noise(float x, float y, uint32_t seed) {
  const int32_t xi = static_cast<int32_t>(std::floor(x)), yi = static_cast<int32_t>(std::floor(y));
  const float fx = x - xi, fy = y - yi;
  const float sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const float a = hash01(xi, yi, seed), b = hash01(xi + 1, yi, seed);
  const float c = hash01(xi, yi + 1, seed), d = hash01(xi + 1, yi + 1, seed);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

}  // namespace

Eigen::Vector3f Material::shade(const Eigen::Vector2f& uv) const {
  const float u = uv.x() / scale, v = uv.y() / scale;
  switch (texture) {
    case Texture::kSolid:
      return albedo * (0.9f + 0.1f * value_noise(u * 4, v * 4, seed));
    case Texture::kChecker:
      return ((static_cast<int>(std::floor(u)) + static_cast<int>(std::floor(v))) & 1) ? albedo : albedo2;
    case Texture::kPlanks: {  // boards along u, staggered, with grain and per-board tone
      const float row = std::floor(v * 4);
      const float board = std::floor(u + 0.37f * row);
      const float tone = 0.75f + 0.25f * hash01(static_cast<int32_t>(board), static_cast<int32_t>(row), seed);
      const float grain = 0.9f + 0.1f * std::sin(60.0f * v + 6.0f * value_noise(u * 3, v * 12, seed));
      const bool seam = (v * 4 - row) < 0.04f || (u + 0.37f * row - board) < 0.01f;
      return (seam ? albedo2 : albedo) * tone * grain;
    }
    case Texture::kTiles: {
      const float fu = u - std::floor(u), fv = v - std::floor(v);
      if (fu < 0.05f || fv < 0.05f) return albedo2;
      return albedo *
             (0.85f + 0.15f * hash01(static_cast<int32_t>(std::floor(u)), static_cast<int32_t>(std::floor(v)), seed));
    }
    case Texture::kStripes:
      return (std::sin(u * 6.2831853f) > 0.3f) ? albedo : albedo2;
    case Texture::kNoise: {
      const float n = 0.6f * value_noise(u * 2, v * 2, seed) + 0.4f * value_noise(u * 7, v * 7, seed + 1);
      return albedo2 + (albedo - albedo2) * n;
    }
  }
  return albedo;
}

namespace {
// Each shape's intersection: `best` becomes this object's hit where it is nearer than best.t.

// From inside the room: the first wall the ray reaches.
void hit_room(const Eigen::Vector3f& size, int32_t i, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
              float t_max, Hit& best) {
  float t = t_max;
  int face = -1;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(d[axis]) < 1e-9f) continue;
    const float bound = d[axis] > 0 ? size[axis] : 0.0f;
    const float ta = (bound - o[axis]) / d[axis];
    if (ta > t_min && ta < t) {
      t = ta;
      face = axis * 2 + (d[axis] > 0 ? 1 : 0);
    }
  }
  if (face < 0 || t >= best.t) return;
  best.t = t;
  best.object = i;
  const Eigen::Vector3f p = o + t * d;
  // faces: y- floor (0), y+ ceiling (1), x- x+ z- z+ walls (2..5)
  const int axis = face / 2;
  const bool positive = face % 2 == 1;
  best.normal = Eigen::Vector3f::Zero();
  best.normal[axis] = positive ? -1.0f : 1.0f;
  if (axis == 1) {
    best.face = positive ? 1 : 0;
    best.uv = {p.x(), p.z()};
  } else if (axis == 0) {
    best.face = positive ? 3 : 2;
    best.uv = {p.z(), p.y()};
  } else {
    best.face = positive ? 5 : 4;
    best.uv = {p.x(), p.y()};
  }
}

void hit_box(const Object& ob, int32_t i, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, Hit& best) {
  const float c = std::cos(ob.yaw), s = std::sin(ob.yaw);
  // world -> local: rotate by -yaw about y
  const Eigen::Vector3f ro = o - ob.center;
  const Eigen::Vector3f lo(c * ro.x() - s * ro.z(), ro.y(), s * ro.x() + c * ro.z());
  const Eigen::Vector3f ld(c * d.x() - s * d.z(), d.y(), s * d.x() + c * d.z());
  float t0 = t_min, t1 = best.t;
  int enter_axis = -1;
  float enter_sign = 0;
  bool miss = false;
  for (int a = 0; a < 3 && !miss; ++a) {
    if (std::abs(ld[a]) < 1e-9f) {
      if (std::abs(lo[a]) > ob.half[a]) miss = true;
      continue;
    }
    float ta = (-ob.half[a] - lo[a]) / ld[a], tb = (ob.half[a] - lo[a]) / ld[a];
    float sign = -1;
    if (ta > tb) {
      std::swap(ta, tb);
      sign = 1;
    }
    if (ta > t0) {
      t0 = ta;
      enter_axis = a;
      enter_sign = sign;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) miss = true;
  }
  if (miss || enter_axis < 0 || t0 >= best.t) return;
  best.t = t0;
  best.object = i;
  Eigen::Vector3f ln = Eigen::Vector3f::Zero();
  ln[enter_axis] = enter_sign;
  best.normal = Eigen::Vector3f(c * ln.x() + s * ln.z(), ln.y(), -s * ln.x() + c * ln.z());
  const Eigen::Vector3f lp = lo + t0 * ld;
  best.uv = enter_axis == 0   ? Eigen::Vector2f(lp.z(), lp.y())
            : enter_axis == 1 ? Eigen::Vector2f(lp.x(), lp.z())
                              : Eigen::Vector2f(lp.x(), lp.y());
}

void hit_cylinder(const Object& ob, int32_t i, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                  Hit& best) {
  const float r = ob.half.x(), h = ob.half.y();
  const float ox = o.x() - ob.center.x(), oz = o.z() - ob.center.z();
  const float a = d.x() * d.x() + d.z() * d.z();
  // top cap
  if (std::abs(d.y()) > 1e-9f) {
    const float tc = (ob.center.y() + h - o.y()) / d.y();
    const float px = ox + tc * d.x(), pz = oz + tc * d.z();
    if (tc > t_min && tc < best.t && px * px + pz * pz <= r * r) {
      best.t = tc;
      best.object = i;
      best.normal = {0, d.y() < 0 ? 1.0f : -1.0f, 0};
      best.uv = {px, pz};
    }
  }
  if (a < 1e-12f) return;
  const float b = 2 * (ox * d.x() + oz * d.z()), cc = ox * ox + oz * oz - r * r;
  const float disc = b * b - 4 * a * cc;
  if (disc < 0) return;
  const float sq = std::sqrt(disc);
  for (const float t : {(-b - sq) / (2 * a), (-b + sq) / (2 * a)}) {
    if (t <= t_min || t >= best.t) continue;
    const float y = o.y() + t * d.y();
    if (y < ob.center.y() || y > ob.center.y() + h) continue;
    const float px = ox + t * d.x(), pz = oz + t * d.z();
    best.t = t;
    best.object = i;
    best.normal = Eigen::Vector3f(px, 0, pz) / r;
    if (best.normal.dot(d) > 0) best.normal = -best.normal;  // seen from inside
    best.uv = {std::atan2(pz, px) * r, y};
    break;
  }
}

void hit_sphere(const Object& ob, int32_t i, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                Hit& best) {
  const Eigen::Vector3f oc = o - ob.center;
  const float a = d.squaredNorm(), b = 2 * oc.dot(d), cc = oc.squaredNorm() - ob.half.x() * ob.half.x();
  const float disc = b * b - 4 * a * cc;
  if (disc < 0) return;
  const float t = (-b - std::sqrt(disc)) / (2 * a);
  if (t <= t_min || t >= best.t) return;
  best.t = t;
  best.object = i;
  best.normal = (oc + t * d).normalized();
  best.uv = {best.normal.x(), best.normal.y()};
}
}  // namespace

Hit Scene::intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max) const {
  Hit best;
  best.t = t_max;
  for (size_t k = 0; k < objects.size(); ++k) {
    const Object& ob = objects[k];
    const auto i = static_cast<int32_t>(k);
    switch (ob.shape) {
      case Shape::kRoom:
        hit_room(size, i, o, d, t_min, t_max, best);
        break;
      case Shape::kBox:
        hit_box(ob, i, o, d, t_min, best);
        break;
      case Shape::kCylinder:
        hit_cylinder(ob, i, o, d, t_min, best);
        break;
      case Shape::kSphere:
        hit_sphere(ob, i, o, d, t_min, best);
        break;
    }
  }
  if (best.object < 0) best.t = 0;
  return best;
}

Eigen::Vector3f Scene::shade(const Hit& hit, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) const {
  if (hit.object < 0) return Eigen::Vector3f::Zero();
  const Object& ob = objects[static_cast<size_t>(hit.object)];
  const Material& m = ob.shape == Shape::kRoom ? room_faces[static_cast<size_t>(hit.face)] : ob.material;
  const Eigen::Vector3f albedo = m.shade(hit.uv);
  const Eigen::Vector3f p = origin + hit.t * dir;
  float light = ambient;
  for (const Light& l : lights) {
    Eigen::Vector3f to = l.position - p;
    const float d2 = to.squaredNorm();
    to /= std::sqrt(d2);
    light += l.intensity * std::max(0.0f, hit.normal.dot(to)) / (1.0f + 0.12f * d2);
  }
  // Salient objects glow a little so they stay distinct in dim corners.
  if (ob.salient) light = std::max(light, 0.7f);
  return albedo * light;
}

Eigen::Vector3f hsv(float h, float s, float v) {
  const float c = v * s, x = c * (1 - std::abs(std::fmod(h * 6, 2.0f) - 1)), m = v - c;
  Eigen::Vector3f rgb;
  const int k = static_cast<int>(h * 6) % 6;
  rgb = k == 0   ? Eigen::Vector3f(c, x, 0)
        : k == 1 ? Eigen::Vector3f(x, c, 0)
        : k == 2 ? Eigen::Vector3f(0, c, x)
        : k == 3 ? Eigen::Vector3f(0, x, c)
        : k == 4 ? Eigen::Vector3f(x, 0, c)
                 : Eigen::Vector3f(c, 0, x);
  return rgb + Eigen::Vector3f::Constant(m);
}

std::vector<int32_t> Scene::salient_objects() const {
  std::vector<int32_t> ids;
  for (size_t i = 0; i < objects.size(); ++i)
    if (objects[i].salient) ids.push_back(static_cast<int32_t>(i));
  return ids;
}

namespace {

Material random_material(std::mt19937_64& rng, bool muted) {
  std::uniform_real_distribution<float> u(0, 1);
  Material m;
  const float hue = u(rng);
  m.albedo = hsv(hue, muted ? 0.15f + 0.35f * u(rng) : 0.55f, 0.3f + 0.45f * u(rng));
  m.albedo2 = m.albedo * (0.4f + 0.3f * u(rng));
  const Texture kinds[] = {Texture::kSolid, Texture::kChecker, Texture::kPlanks,
                           Texture::kTiles, Texture::kStripes, Texture::kNoise};
  m.texture = kinds[rng() % 6];
  m.scale = 0.2f + 0.8f * u(rng);
  m.seed = static_cast<uint32_t>(rng());
  return m;
}

using Uniform = std::uniform_real_distribution<float>;

// The room's size and its floor, ceiling and wall materials.
void add_room(std::mt19937_64& rng, Uniform& u, Scene& s) {
  s.size = {4.5f + 3.0f * u(rng), 2.5f + 0.5f * u(rng), 4.5f + 3.5f * u(rng)};
  Object room;
  room.shape = Shape::kRoom;
  room.name = "room";
  s.objects.push_back(room);
  Material floor = random_material(rng, true);
  floor.texture = u(rng) < 0.5f ? Texture::kPlanks : Texture::kTiles;
  floor.scale = 0.4f + 0.6f * u(rng);
  Material ceiling;
  ceiling.albedo = Eigen::Vector3f::Constant(0.85f);
  ceiling.texture = Texture::kNoise;
  ceiling.albedo2 = Eigen::Vector3f::Constant(0.75f);
  s.room_faces = {floor, ceiling};
  const Material wall_a = random_material(rng, true), wall_b = random_material(rng, true);
  for (int w = 0; w < 4; ++w) s.room_faces.push_back(w % 2 ? wall_b : wall_a);
}

// Furniture in the band along the walls; the centre stays walkable. Returns the (x, y, z, radius)
// of the surfaces that hold salient objects.
std::vector<Eigen::Vector4f> add_furniture(std::mt19937_64& rng, Uniform& u, Scene& s) {
  const int furniture = 4 + static_cast<int>(rng() % 5);
  std::vector<Eigen::Vector4f> tops;  // (x, y, z, radius) of surfaces that hold salient objects
  for (int f = 0; f < furniture; ++f) {
    Object ob;
    const int wall = static_cast<int>(rng() % 4);
    const float along = 0.6f + (wall < 2 ? s.size.z() : s.size.x()) * 0.8f * u(rng);
    const float depth = 0.25f + 0.3f * u(rng);
    const float off = 0.05f + depth + 0.1f * u(rng);
    Eigen::Vector3f c(0, 0, 0);
    if (wall == 0) c = {off, 0, std::min(along, s.size.z() - 0.6f)};
    if (wall == 1) c = {s.size.x() - off, 0, std::min(along, s.size.z() - 0.6f)};
    if (wall == 2) c = {std::min(along, s.size.x() - 0.6f), 0, off};
    if (wall == 3) c = {std::min(along, s.size.x() - 0.6f), 0, s.size.z() - off};
    ob.material = random_material(rng, u(rng) < 0.6f);
    if (u(rng) < 0.7f) {  // table, cabinet or shelf
      ob.shape = Shape::kBox;
      const float h = u(rng) < 0.6f ? 0.7f + 0.1f * u(rng) : 1.2f + 0.8f * u(rng);
      const float w = 0.4f + 0.5f * u(rng);
      ob.half = wall < 2 ? Eigen::Vector3f(depth, h / 2, w) : Eigen::Vector3f(w, h / 2, depth);
      ob.center = {c.x(), h / 2, c.z()};
      ob.yaw = 0.15f * (u(rng) - 0.5f);
      ob.name = h < 1 ? "table" : "shelf";
      tops.emplace_back(c.x(), h, c.z(), std::min(w, depth) * 0.6f);
    } else {  // bin, stool or column
      ob.shape = Shape::kCylinder;
      const float r = 0.15f + 0.2f * u(rng), h = 0.4f + 1.2f * u(rng);
      ob.half = {r, h, r};
      ob.center = {c.x(), 0, c.z()};
      ob.name = "cylinder";
      tops.emplace_back(c.x(), h, c.z(), r * 0.5f);
    }
    s.objects.push_back(ob);
  }
  return tops;
}

// Salient objects: saturated, evenly spread hues; on tops and on the floor by the walls.
void add_salient_objects(std::mt19937_64& rng, Uniform& u, Scene& s, const std::vector<Eigen::Vector4f>& tops,
                         double salient_scale) {
  const int salient = 5 + static_cast<int>(rng() % 5);
  const float hue0 = u(rng);
  for (int k = 0; k < salient; ++k) {
    Object ob;
    ob.salient = true;
    ob.material.albedo = hsv(std::fmod(hue0 + static_cast<float>(k) / salient, 1.0f), 0.9f, 0.95f);
    ob.material.texture = Texture::kSolid;
    const float size = (0.06f + 0.07f * u(rng)) * static_cast<float>(salient_scale);
    Eigen::Vector3f base;
    if (k < static_cast<int>(tops.size()) && u(rng) < 0.85f) {
      const Eigen::Vector4f& t = tops[static_cast<size_t>(k)];
      base = {t.x() + t.w() * (u(rng) - 0.5f), t.y(), t.z() + t.w() * (u(rng) - 0.5f)};
    } else {
      const float m = 0.4f + 0.4f * u(rng);
      base = u(rng) < 0.5f ? Eigen::Vector3f(m + (s.size.x() - 2 * m) * u(rng), 0, u(rng) < 0.5f ? m : s.size.z() - m)
                           : Eigen::Vector3f(u(rng) < 0.5f ? m : s.size.x() - m, 0, m + (s.size.z() - 2 * m) * u(rng));
    }
    if (u(rng) < 0.5f) {
      ob.shape = Shape::kSphere;
      ob.half = Eigen::Vector3f::Constant(size);
      ob.center = base + Eigen::Vector3f(0, size, 0);
      ob.name = "ball";
    } else {
      ob.shape = Shape::kBox;
      ob.half = Eigen::Vector3f::Constant(size);
      ob.center = base + Eigen::Vector3f(0, size, 0);
      ob.yaw = 3.14159f * u(rng);
      ob.name = "cube";
    }
    s.objects.push_back(ob);
  }
}

void add_lights(std::mt19937_64& rng, Uniform& u, Scene& s) {
  const int lights = 2 + static_cast<int>(rng() % 2);
  for (int l = 0; l < lights; ++l)
    s.lights.push_back(
        {Eigen::Vector3f(s.size.x() * (0.2f + 0.6f * u(rng)), s.size.y() - 0.2f, s.size.z() * (0.2f + 0.6f * u(rng))),
         0.7f + 0.6f * u(rng)});
  s.ambient = 0.18f + 0.12f * u(rng);
}
}  // namespace

Scene generate_scene(uint64_t seed, double salient_scale) {
  std::mt19937_64 rng(seed);
  Uniform u(0, 1);
  Scene s;
  add_room(rng, u, s);
  const std::vector<Eigen::Vector4f> tops = add_furniture(rng, u, s);
  add_salient_objects(rng, u, s, tops, salient_scale);
  add_lights(rng, u, s);
  return s;
}

}  // namespace egom2p::data::synth
