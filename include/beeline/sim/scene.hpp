// Procedural, deterministic scenes for the synthetic coaxial world (desktop
// only: heap, virtual calls, double).
//
// World frame: like the body frame of geometry.md, z DOWN (x north/along the
// track, y east/right). The aircraft's body-to-world rotation is
// R = R_y(theta) R_x(phi); yaw is always zero, so the rig's axis (body x)
// points along world x at zero pitch.
//
// A scene answers three questions: where the front camera's nodal point is
// for a pose (origin()), where a ray first hits (intersect()), and what grey
// level the hit has (radiance(), with the ray's footprint for anti-aliasing).
// Shading is pure albedo (no lighting, no view dependence), so both cameras
// see the same grey level at a point, as the matcher assumes.
//
// Scenes:
//   ArenaScene    the box of the chapter's range test (section 3.3), lined
//                 with black circles on white;
//   TerrainScene  a textured height field with hills and a ridge, optional
//                 gorge walls and a cylindrical obstacle; with zero relief it
//                 is the flat textured ground plane.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "beeline/sim/texture.hpp"

namespace beeline::sim {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(const Vec3& a, const Vec3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, const Vec3& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const Vec3& a, const Vec3& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(const Vec3& a) noexcept { return std::sqrt(dot(a, a)); }

// The aircraft's pose. height_m: of the front nodal point above the ground
// vertically below it (arena: above the floor). x_m, y_m: position in the
// world (arena: from the box's centre; terrain: along and across the track).
struct RenderPose {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double height_m = 1.0;
  double x_m = 0.0;
  double y_m = 0.0;
};

// Body-to-world rotation R = R_y(theta) R_x(phi), row-major.
struct Rot3 {
  double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  Vec3 operator*(const Vec3& v) const noexcept {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  Rot3 operator*(const Rot3& o) const noexcept {
    Rot3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = m[i][0] * o.m[0][j] + m[i][1] * o.m[1][j] + m[i][2] * o.m[2][j];
    return r;
  }
  Rot3 transposed() const noexcept {
    Rot3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = m[j][i];
    return r;
  }
};

inline Rot3 body_to_world(double roll, double pitch) noexcept {
  const double cf = std::cos(roll), sf = std::sin(roll), ct = std::cos(pitch), st = std::sin(pitch);
  Rot3 r;
  const double m[3][3] = {{ct, st * sf, st * cf}, {0, cf, -sf}, {-st, ct * sf, ct * cf}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = m[i][j];
  return r;
}

// The first hit of a ray o + t d (t > 0). surface: a scene-specific id.
struct Hit {
  double t = std::numeric_limits<double>::infinity();
  int surface = -1;
  Vec3 p;       // world point
  Vec3 normal;  // unit, either orientation
};

// A plane in the world: points P with dot(normal, P) = offset, normal unit
// and pointing down into the ground (world +z for level ground).
struct WorldPlane {
  Vec3 normal{0, 0, 1};
  double offset = 0.0;
};

class Scene {
 public:
  virtual ~Scene() = default;
  virtual std::string name() const = 0;
  // World position of the front camera's nodal point at the pose; false if
  // the pose is not possible in this scene (outside the arena, underground).
  virtual bool origin(const RenderPose& pose, Vec3& o) const noexcept = 0;
  // The first hit along o + t d, t > 0; false if none (sky, or beyond range).
  virtual bool intersect(const Vec3& o, const Vec3& d, Hit& h) const noexcept = 0;
  // Grey level (0..255, unclipped) at a hit. spread: the ray's footprint
  // angle (rad), so that the footprint on the surface is about spread * t * |d|.
  virtual double radiance(const Hit& h, const Vec3& d, double spread) const noexcept = 0;
  // The ground's plane under the pose (arena: the floor; terrain: the
  // tangent plane of the height field at the point vertically below).
  virtual WorldPlane ground_plane(const RenderPose& pose) const noexcept = 0;
  // Whether a surface id is the ground (for the truth's plane fit).
  virtual bool is_ground(int surface) const noexcept = 0;
};

// ---------------------------------------------------------------- arena

// The range-test arena of the chapter (section 3.3): a closed box of
// length x width x height = 3200 x 2350 x 1150 mm, long side along world x,
// centred on the world origin, every inner face lined with black circles of
// 65 mm to 150 mm diameter on white. The pose's height is above the floor
// (world z = +height/2): the default 0.575 m puts the rig's axis at
// mid-height, as in the chapter (floor 0.575 m from the axis).
//
// Circles: random sequential packing per face ("dart throwing"), drawn once
// at construction from splitmix64(seed, face): a candidate of uniform
// diameter in [65, 150] mm at a uniform centre (up to a radius beyond the
// face's edges, so that circles are cut by the corners like a lining) is kept
// if it stays gap_m clear of every circle kept so far. A fixed number of
// candidates per square metre gives about 45 % black. A grid of 50 mm cells
// lists the circles reaching each cell, so a query tests a handful.
// Edges are anti-aliased analytically: black coverage is a linear ramp over
// the ray's footprint across the edge (supersampling integrates it further).
struct ArenaParams {
  double length_m = 3.2;   // along x
  double width_m = 2.35;   // along y
  double height_m = 1.15;  // along z
  double min_diameter_m = 0.065;
  double max_diameter_m = 0.150;
  double gap_m = 0.008;
  double candidates_per_m2 = 1500.0;
  double white = 225.0;
  double black = 25.0;
  std::uint64_t seed = 1;
};

class ArenaScene final : public Scene {
 public:
  enum Face : int { floor_face = 0, ceiling_face, left_wall, right_wall, rear_wall, front_wall };

  explicit ArenaScene(const ArenaParams& p = {}) : p_(p), hx_(0.5 * p.length_m), hy_(0.5 * p.width_m), hz_(0.5 * p.height_m) {
    for (int f = 0; f < 6; ++f) build_face(f);
  }

  const ArenaParams& params() const noexcept { return p_; }
  std::string name() const override { return "arena"; }
  std::size_t circle_count(int face) const noexcept { return faces_[face].circles.size(); }

  bool origin(const RenderPose& pose, Vec3& o) const noexcept override {
    o = {pose.x_m, pose.y_m, hz_ - pose.height_m};
    return std::fabs(o.x) < hx_ && std::fabs(o.y) < hy_ && std::fabs(o.z) < hz_;
  }

  bool intersect(const Vec3& o, const Vec3& d, Hit& h) const noexcept override {
    // From inside the box: the exit point, the nearest of the three slabs.
    double t = std::numeric_limits<double>::infinity();
    int face = -1;
    if (d.x != 0.0) {
      const double tx = ((d.x > 0 ? hx_ : -hx_) - o.x) / d.x;
      if (tx < t) t = tx, face = d.x > 0 ? front_wall : rear_wall;
    }
    if (d.y != 0.0) {
      const double ty = ((d.y > 0 ? hy_ : -hy_) - o.y) / d.y;
      if (ty < t) t = ty, face = d.y > 0 ? right_wall : left_wall;
    }
    if (d.z != 0.0) {
      const double tz = ((d.z > 0 ? hz_ : -hz_) - o.z) / d.z;
      if (tz < t) t = tz, face = d.z > 0 ? floor_face : ceiling_face;
    }
    if (face < 0 || !(t > 0.0)) return false;
    h.t = t;
    h.surface = face;
    h.p = o + t * d;
    h.normal = face <= ceiling_face ? Vec3{0, 0, 1} : (face <= right_wall ? Vec3{0, 1, 0} : Vec3{1, 0, 0});
    return true;
  }

  double radiance(const Hit& h, const Vec3& d, double spread) const noexcept override {
    double u = 0, v = 0;
    face_coords(h.surface, h.p, u, v);
    const double dn = norm(d);
    const double cos_i = std::fabs(dot(h.normal, d)) / dn;
    // Footprint across an edge: between the short and the long axis of the
    // footprint ellipse (geometric mean), never below a tenth of a millimetre.
    const double w = std::max(1e-4, spread * h.t * dn / std::sqrt(std::max(cos_i, 1e-3)));
    const double dist = circle_distance(h.surface, u, v);
    const double black = std::clamp(0.5 - dist / w, 0.0, 1.0);
    return p_.white + (p_.black - p_.white) * black;
  }

  WorldPlane ground_plane(const RenderPose&) const noexcept override { return {{0, 0, 1}, hz_}; }
  bool is_ground(int surface) const noexcept override { return surface == floor_face; }

  // Signed distance (m) from (u, v) on a face to the nearest circle's edge,
  // negative inside; +1 where no circle is within a grid cell.
  double circle_distance(int face, double u, double v) const noexcept {
    const FaceCircles& fc = faces_[face];
    const int i = std::clamp(static_cast<int>(std::floor((u - fc.u0) / cell_m)), 0, fc.nu - 1);
    const int j = std::clamp(static_cast<int>(std::floor((v - fc.v0) / cell_m)), 0, fc.nv - 1);
    const std::size_t cell = static_cast<std::size_t>(j) * static_cast<std::size_t>(fc.nu) + static_cast<std::size_t>(i);
    double best = 1.0;
    for (std::uint32_t n = fc.cell_start[cell]; n < fc.cell_start[cell + 1]; ++n) {
      const Circle& c = fc.circles[fc.cell_items[n]];
      best = std::min(best, std::hypot(u - c.u, v - c.v) - c.r);
    }
    return best;
  }

 private:
  static constexpr double cell_m = 0.05;
  static constexpr double list_margin_m = 0.01;
  struct Circle {
    double u, v, r;
  };
  struct FaceCircles {
    double u0 = 0, v0 = 0;  // grid origin
    int nu = 0, nv = 0;
    std::vector<Circle> circles;
    std::vector<std::uint32_t> cell_start;  // nu * nv + 1
    std::vector<std::uint32_t> cell_items;
  };

  // Face coordinates in metres: floor and ceiling (x, y), side walls (x, z),
  // end walls (y, z).
  static void face_coords(int face, const Vec3& p, double& u, double& v) noexcept {
    if (face <= ceiling_face) {
      u = p.x, v = p.y;
    } else if (face <= right_wall) {
      u = p.x, v = p.z;
    } else {
      u = p.y, v = p.z;
    }
  }

  void build_face(int face) {
    double hu = 0, hv = 0;
    if (face <= ceiling_face) {
      hu = hx_, hv = hy_;
    } else if (face <= right_wall) {
      hu = hx_, hv = hz_;
    } else {
      hu = hy_, hv = hz_;
    }
    FaceCircles& fc = faces_[face];
    const double rmax = 0.5 * p_.max_diameter_m;
    const double ext = rmax;  // centres up to a radius beyond the edges
    fc.u0 = -hu - ext - rmax;
    fc.v0 = -hv - ext - rmax;
    fc.nu = static_cast<int>(std::ceil(2.0 * (hu + ext + rmax) / cell_m));
    fc.nv = static_cast<int>(std::ceil(2.0 * (hv + ext + rmax) / cell_m));
    const std::size_t cells = static_cast<std::size_t>(fc.nu) * static_cast<std::size_t>(fc.nv);
    std::vector<std::vector<std::uint32_t>> grid(cells);
    const auto cell_range = [&](double cu, double cv, double r, int& i0, int& i1, int& j0, int& j1) {
      i0 = std::clamp(static_cast<int>(std::floor((cu - r - fc.u0) / cell_m)), 0, fc.nu - 1);
      i1 = std::clamp(static_cast<int>(std::floor((cu + r - fc.u0) / cell_m)), 0, fc.nu - 1);
      j0 = std::clamp(static_cast<int>(std::floor((cv - r - fc.v0) / cell_m)), 0, fc.nv - 1);
      j1 = std::clamp(static_cast<int>(std::floor((cv + r - fc.v0) / cell_m)), 0, fc.nv - 1);
    };
    SplitMix64 rng(p_.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(face) * 0xD1B54A32D192ED03ull + 1);
    const double area = 4.0 * (hu + ext) * (hv + ext);
    const auto attempts = static_cast<long>(p_.candidates_per_m2 * area);
    for (long a = 0; a < attempts; ++a) {
      const double r = 0.5 * (p_.min_diameter_m + (p_.max_diameter_m - p_.min_diameter_m) * rng.uniform());
      const double cu = -hu - ext + 2.0 * (hu + ext) * rng.uniform();
      const double cv = -hv - ext + 2.0 * (hv + ext) * rng.uniform();
      int i0, i1, j0, j1;
      // A circle closer than r + gap overlaps the disc grown by the gap, so
      // it is listed in one of the cells that grown disc reaches.
      cell_range(cu, cv, r + p_.gap_m, i0, i1, j0, j1);
      bool clear = true;
      for (int j = j0; j <= j1 && clear; ++j)
        for (int i = i0; i <= i1 && clear; ++i)
          for (std::uint32_t n : grid[static_cast<std::size_t>(j) * static_cast<std::size_t>(fc.nu) + static_cast<std::size_t>(i)]) {
            const Circle& c = fc.circles[n];
            if (std::hypot(cu - c.u, cv - c.v) < r + c.r + p_.gap_m) {
              clear = false;
              break;
            }
          }
      if (!clear) continue;
      const auto idx = static_cast<std::uint32_t>(fc.circles.size());
      fc.circles.push_back({cu, cv, r});
      cell_range(cu, cv, r + list_margin_m, i0, i1, j0, j1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          grid[static_cast<std::size_t>(j) * static_cast<std::size_t>(fc.nu) + static_cast<std::size_t>(i)].push_back(idx);
    }
    // Each circle is listed in every cell its disc, grown by list_margin_m,
    // reaches: exact distances wherever an anti-aliasing ramp can be nonzero
    // (footprints up to 2 list_margin_m).
    fc.cell_start.assign(cells + 1, 0);
    for (std::size_t c = 0; c < cells; ++c) fc.cell_start[c + 1] = fc.cell_start[c] + static_cast<std::uint32_t>(grid[c].size());
    fc.cell_items.reserve(fc.cell_start[cells]);
    for (const auto& g : grid) fc.cell_items.insert(fc.cell_items.end(), g.begin(), g.end());
  }

  ArenaParams p_;
  double hx_, hy_, hz_;
  FaceCircles faces_[6];
};

// ---------------------------------------------------------------- texture tile

// The band-limited texture of texture.hpp made periodic, so that it can
// cover an unbounded ground: the same spectrum (40 sinusoids, wavelengths
// 3 to 40 units, log-uniform, random directions and phases from splitmix64)
// with each wave vector snapped to the tile's lattice (2 pi (m, n) / period).
// It is rasterised once at samples_per_unit texels per unit and kept with a
// box-filtered mip pyramid; sample() interpolates trilinearly at the level
// matching the footprint, so distant surfaces are band-limited, not aliased.
class TiledTexture {
 public:
  explicit TiledTexture(std::uint64_t seed, int period_log2 = 8, int samples_per_unit_log2 = 2)
      : period_(1 << period_log2), spu_(1 << samples_per_unit_log2) {
    constexpr double two_pi = 6.283185307179586476925286766559;
    const int n = period_ * spu_;
    std::vector<float> base(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0f);
    std::vector<double> sx(static_cast<std::size_t>(n)), cx(static_cast<std::size_t>(n));
    std::vector<double> sy(static_cast<std::size_t>(n)), cy(static_cast<std::size_t>(n));
    SplitMix64 rng(seed);
    for (int w = 0; w < Texture::components; ++w) {
      const double wavelength =
          Texture::min_wavelength * std::pow(Texture::max_wavelength / Texture::min_wavelength, rng.uniform());
      const double direction = two_pi * rng.uniform();
      const double phase = two_pi * rng.uniform();
      double m = std::round(period_ * std::cos(direction) / wavelength);
      const double l = std::round(period_ * std::sin(direction) / wavelength);
      if (m == 0.0 && l == 0.0) m = 1.0;
      const double kx = two_pi * m / period_;
      const double ky = two_pi * l / period_;
      for (int i = 0; i < n; ++i) {
        const double x = static_cast<double>(i) / spu_;
        sx[static_cast<std::size_t>(i)] = std::sin(kx * x);
        cx[static_cast<std::size_t>(i)] = std::cos(kx * x);
        sy[static_cast<std::size_t>(i)] = std::sin(ky * x + phase);
        cy[static_cast<std::size_t>(i)] = std::cos(ky * x + phase);
      }
      // sin(kx x + ky y + p) = sin(kx x) cos(ky y + p) + cos(kx x) sin(ky y + p)
      for (int j = 0; j < n; ++j) {
        float* row = base.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(n);
        const double a = cy[static_cast<std::size_t>(j)];
        const double b = sy[static_cast<std::size_t>(j)];
        for (int i = 0; i < n; ++i)
          row[i] += static_cast<float>(sx[static_cast<std::size_t>(i)] * a + cx[static_cast<std::size_t>(i)] * b);
      }
    }
    for (float& v : base) v = static_cast<float>(Texture::mean + Texture::amplitude * static_cast<double>(v));
    levels_.push_back(std::move(base));
    for (int size = n / 2; size >= 1; size /= 2) {
      const std::vector<float>& fine = levels_.back();
      const int fs = size * 2;
      std::vector<float> coarse(static_cast<std::size_t>(size) * static_cast<std::size_t>(size));
      for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
          const std::size_t a = static_cast<std::size_t>(2 * j) * static_cast<std::size_t>(fs) + static_cast<std::size_t>(2 * i);
          coarse[static_cast<std::size_t>(j) * static_cast<std::size_t>(size) + static_cast<std::size_t>(i)] =
              0.25f * (fine[a] + fine[a + 1] + fine[a + static_cast<std::size_t>(fs)] + fine[a + static_cast<std::size_t>(fs) + 1]);
        }
      levels_.push_back(std::move(coarse));
    }
  }

  int period() const noexcept { return period_; }

  // The texture at (u, v) (units), averaged over a footprint of about
  // `footprint` units.
  double sample(double u, double v, double footprint) const noexcept {
    const double lod = std::log2(std::max(footprint * spu_, 1.0));
    const int max_level = static_cast<int>(levels_.size()) - 1;
    if (lod >= max_level) return levels_.back()[0];
    const int l0 = static_cast<int>(lod);
    const double f = lod - l0;
    const double a = bilinear(l0, u, v);
    if (f <= 0.0) return a;
    return a + f * (bilinear(l0 + 1, u, v) - a);
  }

 private:
  double bilinear(int level, double u, double v) const noexcept {
    const int size = (period_ * spu_) >> level;
    const double scale = static_cast<double>(spu_) / static_cast<double>(1 << level);
    // Texel centres of level l sit at (i + 1/2) 2^l - 1/2 level-0 texels;
    // at level 0 the texel i is the point u = i / spu.
    const double x = u * scale - (level == 0 ? 0.0 : 0.5 - 0.5 / (1 << level));
    const double y = v * scale - (level == 0 ? 0.0 : 0.5 - 0.5 / (1 << level));
    const double fx0 = std::floor(x);
    const double fy0 = std::floor(y);
    const double fx = x - fx0;
    const double fy = y - fy0;
    const auto mask = static_cast<std::int64_t>(size - 1);
    const std::int64_t ix = static_cast<std::int64_t>(fx0) & mask;
    const std::int64_t iy = static_cast<std::int64_t>(fy0) & mask;
    const std::int64_t ix1 = (ix + 1) & mask;
    const std::int64_t iy1 = (iy + 1) & mask;
    const std::vector<float>& t = levels_[static_cast<std::size_t>(level)];
    const auto at = [&](std::int64_t i, std::int64_t j) {
      return static_cast<double>(t[static_cast<std::size_t>(j * size + i)]);
    };
    const double top = at(ix, iy) + fx * (at(ix1, iy) - at(ix, iy));
    const double bottom = at(ix, iy1) + fx * (at(ix1, iy1) - at(ix, iy1));
    return top + fy * (bottom - top);
  }

  int period_;
  int spu_;
  std::vector<std::vector<float>> levels_;
};

// ---------------------------------------------------------------- terrain

// A smooth height field (elevation e(x, y), metres, UP), textured, with
// optional gorge walls and an obstacle:
//   e = sum_i A_i sin(k_i . (x, y) + p_i)                 three rolling waves
//     + A_r exp(-((x - x_r) / w_r)^2) (1 + 0.3 sin(y / w_r))   a ridge across the track
// Wave directions and phases come from splitmix64(seed). The ground surface
// is world z = -e(x, y). With hill_amplitude_m = ridge_height_m = 0 it is the
// flat ground plane z = 0.
// Gorge walls: vertical planes y = +-gorge_half_width_m. Obstacle: a vertical
// cylinder standing on the ground, top cap obstacle_height_m above the
// ground at its centre.
// Texture: two TiledTextures, a fine one (texture_scale_m metres per unit:
// wavelengths 0.15 m to 2 m at 0.05 m) and a coarse one 13.7 x larger, so
// that the fine tile's 12.8 m period does not repeat visibly; planar
// projection on (x, y) for the ground and the cylinder's cap, (x, z) on the
// gorge walls, (arc length, z) on the cylinder.
// Intersection: sphere tracing against the Lipschitz bound of e, with steps
// of at least 5 % of the distance travelled (so grazing rays do not creep: a
// crest thinner than that, seen at grazing incidence, can be stepped over),
// bisection where a step lands below the ground, then Newton on the exact e
// to 1e-12 relative.
struct TerrainParams {
  std::uint64_t seed = 1;
  double hill_amplitude_m = 1.5;  // of each of the three waves
  double hill_wavelength_m = 90.0;  // the waves are 1, 1.6 and 2.7 x this
  double ridge_height_m = 4.0;
  double ridge_x_m = 45.0;
  double ridge_width_m = 15.0;
  bool gorge = false;
  double gorge_half_width_m = 12.0;
  // The walls stand only for gorge_x_start_m <= x <= gorge_x_end_m (open
  // ends; the default: along the whole track).
  double gorge_x_start_m = -std::numeric_limits<double>::infinity();
  double gorge_x_end_m = std::numeric_limits<double>::infinity();
  bool obstacle = false;
  double obstacle_x_m = 20.0;
  double obstacle_y_m = 3.0;
  double obstacle_radius_m = 1.5;
  double obstacle_height_m = 8.0;
  double texture_scale_m = 0.05;
  double max_range_m = 1500.0;
};

class TerrainScene final : public Scene {
 public:
  enum Surface : int { ground = 0, gorge_wall = 1, obstacle_side = 2, obstacle_top = 3 };

  explicit TerrainScene(const TerrainParams& p = {}) : p_(p), fine_(p.seed ^ 0x5151u), coarse_(p.seed ^ 0xC0A25Eu) {
    constexpr double two_pi = 6.283185307179586476925286766559;
    SplitMix64 rng(p.seed * 0x2545F4914F6CDD1Dull + 7);
    const double scales[3] = {1.0, 1.6, 2.7};
    lipschitz_ = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double dir = two_pi * rng.uniform();
      const double k = two_pi / (p.hill_wavelength_m * scales[i]);
      waves_[i] = {k * std::cos(dir), k * std::sin(dir), two_pi * rng.uniform(), p.hill_amplitude_m};
      lipschitz_ += std::fabs(p.hill_amplitude_m) * k;
    }
    // |d/dx| <= A 1.3 sqrt(2/e) / w, |d/dy| <= A 0.3 / w.
    if (p.ridge_width_m > 0)
      lipschitz_ += std::fabs(p.ridge_height_m) * (1.3 * 0.8578 + 0.3) / p.ridge_width_m;
    max_elevation_ = 3.0 * std::fabs(p.hill_amplitude_m) + 1.3 * std::fabs(p.ridge_height_m);
  }

  const TerrainParams& params() const noexcept { return p_; }
  std::string name() const override { return "terrain"; }
  bool in_gorge(double x) const noexcept { return p_.gorge && x >= p_.gorge_x_start_m && x <= p_.gorge_x_end_m; }

  // Optional speed-up for rendering many frames over one area: tabulates the
  // elevation on a grid (spacing_m) over [x0, x1] x [y0, y1] once; the ray
  // march then interpolates it bilinearly there (elsewhere it evaluates e
  // exactly), and the hit is still refined by Newton on the exact e, so hits
  // stay on the exact surface. The march's safety margin grows by the
  // interpolation's error bound. Returns false (no cache) for a bad grid.
  bool cache_elevation(double x0, double x1, double y0, double y1, double spacing_m) {
    grid_.clear();
    march_tol_ = 1e-4;
    if (!(x1 > x0) || !(y1 > y0) || !(spacing_m > 0.0)) return false;
    const double nxd = std::ceil((x1 - x0) / spacing_m) + 1.0, nyd = std::ceil((y1 - y0) / spacing_m) + 1.0;
    if (nxd * nyd > 64e6) return false;
    gnx_ = static_cast<int>(nxd);
    gny_ = static_cast<int>(nyd);
    gx0_ = x0;
    gy0_ = y0;
    ginv_ = 1.0 / spacing_m;
    grid_.resize(static_cast<std::size_t>(gnx_) * static_cast<std::size_t>(gny_));
    for (int j = 0; j < gny_; ++j)
      for (int i = 0; i < gnx_; ++i)
        grid_[static_cast<std::size_t>(j) * static_cast<std::size_t>(gnx_) + static_cast<std::size_t>(i)] =
            static_cast<float>(elevation(x0 + i * spacing_m, y0 + j * spacing_m));
    // Bilinear error <= h^2 / 8 (|e_xx| + |e_yy|) plus 2 h^2 / 8 |e_xy|, with
    // the second derivatives bounded by sum A k^2 and the ridge's A 4 / w^2.
    double curv = 0.0;
    for (const Wave& w : waves_) curv += std::fabs(w.a) * (w.kx * w.kx + w.ky * w.ky);
    if (p_.ridge_width_m > 0) curv += std::fabs(p_.ridge_height_m) * 1.3 * 6.0 / (p_.ridge_width_m * p_.ridge_width_m);
    grid_margin_ = 2.0 * spacing_m * spacing_m / 8.0 * curv + 1e-6;
    // The march only brackets the hit; Newton on the exact e (quadratic from
    // a centimetre above a surface curving over metres) does the rest.
    march_tol_ = 1e-2;
    return true;
  }
  double lipschitz() const noexcept { return lipschitz_; }

  // Elevation (m, up) and its gradient.
  double elevation(double x, double y) const noexcept {
    double e = 0.0;
    for (const Wave& w : waves_) e += w.a * std::sin(w.kx * x + w.ky * y + w.p);
    if (p_.ridge_height_m != 0.0 && p_.ridge_width_m > 0) {
      const double s = (x - p_.ridge_x_m) / p_.ridge_width_m;
      e += p_.ridge_height_m * std::exp(-s * s) * (1.0 + 0.3 * std::sin(y / p_.ridge_width_m));
    }
    return e;
  }
  void gradient(double x, double y, double& ex, double& ey) const noexcept {
    ex = ey = 0.0;
    for (const Wave& w : waves_) {
      const double c = w.a * std::cos(w.kx * x + w.ky * y + w.p);
      ex += c * w.kx;
      ey += c * w.ky;
    }
    if (p_.ridge_height_m != 0.0 && p_.ridge_width_m > 0) {
      const double wr = p_.ridge_width_m;
      const double s = (x - p_.ridge_x_m) / wr;
      const double g = p_.ridge_height_m * std::exp(-s * s);
      const double m = 1.0 + 0.3 * std::sin(y / wr);
      ex += g * m * (-2.0 * s / wr);
      ey += g * 0.3 * std::cos(y / wr) / wr;
    }
  }

  bool origin(const RenderPose& pose, Vec3& o) const noexcept override {
    o = {pose.x_m, pose.y_m, -(elevation(pose.x_m, pose.y_m) + pose.height_m)};
    if (!(pose.height_m > 0.0)) return false;
    if (in_gorge(pose.x_m) && !(std::fabs(pose.y_m) < p_.gorge_half_width_m)) return false;
    if (p_.obstacle) {
      const double dx = pose.x_m - p_.obstacle_x_m, dy = pose.y_m - p_.obstacle_y_m;
      if (dx * dx + dy * dy <= p_.obstacle_radius_m * p_.obstacle_radius_m && -o.z <= obstacle_top_elevation())
        return false;
    }
    return true;
  }

  bool intersect(const Vec3& o, const Vec3& d, Hit& h) const noexcept override {
    double t_end = p_.max_range_m / norm(d);
    Hit best;
    if (p_.gorge && d.y != 0.0) {
      const double t = ((d.y > 0 ? p_.gorge_half_width_m : -p_.gorge_half_width_m) - o.y) / d.y;
      const double xw = o.x + t * d.x;
      if (t > 0.0 && t < t_end && xw >= p_.gorge_x_start_m && xw <= p_.gorge_x_end_m) {
        best = {t, gorge_wall, o + t * d, {0, 1, 0}};
        t_end = t;
      }
    }
    if (p_.obstacle) {
      Hit c;
      if (intersect_obstacle(o, d, t_end, c) && c.t < t_end) {
        best = c;
        t_end = c.t;
      }
    }
    double tg = 0.0;
    if (march_ground(o, d, t_end, tg)) {
      const Vec3 p = o + tg * d;
      double ex = 0, ey = 0;
      gradient(p.x, p.y, ex, ey);
      const Vec3 n{ex, ey, 1.0};
      best = {tg, ground, p, (1.0 / norm(n)) * n};
    }
    // A wall or obstacle hit below the ground is hidden by it.
    if (best.surface < 0) return false;
    if (best.surface != ground && -best.p.z < elevation(best.p.x, best.p.y)) return false;
    h = best;
    return true;
  }

  double radiance(const Hit& h, const Vec3& d, double spread) const noexcept override {
    const double dn = norm(d);
    const double cos_i = std::fabs(dot(h.normal, d)) / dn;
    const double w = spread * h.t * dn / std::sqrt(std::max(cos_i, 1e-3));
    double u = h.p.x, v = h.p.y;
    if (h.surface == gorge_wall) {
      v = h.p.z;
    } else if (h.surface == obstacle_side) {
      u = p_.obstacle_radius_m * std::atan2(h.p.y - p_.obstacle_y_m, h.p.x - p_.obstacle_x_m);
      v = h.p.z;
    }
    const double s = p_.texture_scale_m;
    const double sc = s * coarse_ratio;
    const double a = fine_.sample(u / s, v / s, w / s) - Texture::mean;
    const double b = coarse_.sample(u / sc + 17.0, v / sc + 29.0, w / sc) - Texture::mean;
    return Texture::mean + 0.8 * a + 0.6 * b;
  }

  WorldPlane ground_plane(const RenderPose& pose) const noexcept override {
    const double e = elevation(pose.x_m, pose.y_m);
    double ex = 0, ey = 0;
    gradient(pose.x_m, pose.y_m, ex, ey);
    // Surface z + e(x, y) = 0, linearised at (x0, y0):
    // z + e0 + ex (x - x0) + ey (y - y0) = 0.
    const Vec3 n{ex, ey, 1.0};
    const double inv = 1.0 / norm(n);
    return {inv * n, inv * (ex * pose.x_m + ey * pose.y_m - e)};
  }
  bool is_ground(int surface) const noexcept override { return surface == ground; }

 private:
  static constexpr double coarse_ratio = 13.7;
  static constexpr double min_step_fraction = 0.05;
  struct Wave {
    double kx = 0, ky = 0, p = 0, a = 0;
  };

  double obstacle_top_elevation() const noexcept {
    return elevation(p_.obstacle_x_m, p_.obstacle_y_m) + p_.obstacle_height_m;
  }

  // Height of the ray above the ground at t (m).
  double clearance(const Vec3& o, const Vec3& d, double t) const noexcept {
    return -(o.z + t * d.z) - elevation(o.x + t * d.x, o.y + t * d.y);
  }
  // The same from the elevation cache where it covers the point (less the
  // cache's error bound, so that it never says "above" where the exact
  // surface is crossed); exact elsewhere.
  double march_clearance(const Vec3& o, const Vec3& d, double t) const noexcept {
    if (grid_.empty()) return clearance(o, d, t);
    const double x = o.x + t * d.x, y = o.y + t * d.y;
    const double gx = (x - gx0_) * ginv_, gy = (y - gy0_) * ginv_;
    if (!(gx >= 0.0) || !(gy >= 0.0) || gx >= gnx_ - 1 || gy >= gny_ - 1) return clearance(o, d, t);
    const int i = static_cast<int>(gx), j = static_cast<int>(gy);
    const double fx = gx - i, fy = gy - j;
    const float* r0 = grid_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(gnx_) + static_cast<std::size_t>(i);
    const float* r1 = r0 + gnx_;
    const double top = r0[0] + fx * (r0[1] - r0[0]);
    const double bottom = r1[0] + fx * (r1[1] - r1[0]);
    return -(o.z + t * d.z) - (top + fy * (bottom - top)) - grid_margin_;
  }

  bool march_ground(const Vec3& o, const Vec3& d, double t_end, double& t_hit) const noexcept {
    const double dh = std::hypot(d.x, d.y);
    // g(t) falls at most at rate d.z + L |d_h|.
    const double rate = d.z + lipschitz_ * dh;
    double t = 0.0;
    double g = march_clearance(o, d, t);
    if (!(g > 0.0)) return false;
    if (!(rate > 0.0)) return false;
    for (int it = 0; it < 4000; ++it) {
      // Above every hill and climbing: no hit.
      if (d.z <= 0.0 && -(o.z + t * d.z) > max_elevation_) return false;
      if (g < march_tol_) break;
      // The safe step, but at least min_step_fraction of the distance so
      // that grazing rays do not creep; a step that lands below the ground
      // is bisected back to the crossing.
      const double t_next = t + std::max(g / rate, min_step_fraction * t);
      if (t_next > t_end) {
        // The last stretch up to the range limit, in case it crosses.
        if (march_clearance(o, d, t_end) >= 0.0) return false;
        bisect(o, d, t, t_end, g);
        break;
      }
      const double g_next = march_clearance(o, d, t_next);
      if (g_next < 0.0) {
        bisect(o, d, t, t_next, g);
        break;
      }
      t = t_next;
      g = g_next;
    }
    // Newton on g(t) = 0 from just above the surface (the exact e).
    if (!grid_.empty()) g = clearance(o, d, t);
    for (int it = 0; it < 20; ++it) {
      const Vec3 p = o + t * d;
      double ex = 0, ey = 0;
      gradient(p.x, p.y, ex, ey);
      const double slope = -d.z - ex * d.x - ey * d.y;
      if (!(slope < 0.0)) break;
      const double step = -g / slope;
      t += step;
      g = clearance(o, d, t);
      // To 1e-12 relative; with the elevation cache (many frames) to 1 um.
      if (std::fabs(step) < (grid_.empty() ? 1e-12 * (1.0 + t) : 1e-6)) break;
    }
    if (!(t > 0.0) || t > t_end) return false;
    t_hit = t;
    return true;
  }

  // Shrinks [lo, hi] (g(lo) > 0 > g(hi)) to march_tol_ (1e-4 m; 1 cm with the
  // elevation cache), leaving lo and its g.
  void bisect(const Vec3& o, const Vec3& d, double& lo, double hi, double& g_lo) const noexcept {
    const double dn = norm(d);
    for (int it = 0; it < 60 && (hi - lo) * dn > march_tol_; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double gm = march_clearance(o, d, mid);
      if (gm >= 0.0) {
        lo = mid;
        g_lo = gm;
      } else {
        hi = mid;
      }
    }
  }

  bool intersect_obstacle(const Vec3& o, const Vec3& d, double t_end, Hit& h) const noexcept {
    const double top = obstacle_top_elevation();
    const double R = p_.obstacle_radius_m;
    const double ox = o.x - p_.obstacle_x_m, oy = o.y - p_.obstacle_y_m;
    bool found = false;
    // Side: |(o + t d)_xy - c| = R, the entering root, below the top.
    const double a = d.x * d.x + d.y * d.y;
    if (a > 0.0) {
      const double b = ox * d.x + oy * d.y;
      const double c = ox * ox + oy * oy - R * R;
      const double disc = b * b - a * c;
      if (disc >= 0.0 && c > 0.0) {
        const double t = (-b - std::sqrt(disc)) / a;
        if (t > 0.0 && t < t_end && -(o.z + t * d.z) <= top) {
          const Vec3 p = o + t * d;
          h = {t, obstacle_side, p, {(p.x - p_.obstacle_x_m) / R, (p.y - p_.obstacle_y_m) / R, 0.0}};
          t_end = t;
          found = true;
        }
      }
    }
    // Top cap, from above.
    if (d.z > 0.0 && -o.z > top) {
      const double t = (-top - o.z) / d.z;
      const Vec3 p = o + t * d;
      const double px = p.x - p_.obstacle_x_m, py = p.y - p_.obstacle_y_m;
      if (t > 0.0 && t < t_end && px * px + py * py <= R * R) {
        h = {t, obstacle_top, p, {0, 0, 1}};
        found = true;
      }
    }
    return found;
  }

  TerrainParams p_;
  TiledTexture fine_;
  TiledTexture coarse_;
  Wave waves_[3];
  double lipschitz_ = 0.0;
  double max_elevation_ = 0.0;
  std::vector<float> grid_;  // cached elevation, row-major (y rows), empty: none
  int gnx_ = 0, gny_ = 0;
  double gx0_ = 0.0, gy0_ = 0.0, ginv_ = 1.0, grid_margin_ = 0.0;
  double march_tol_ = 1e-4;  // the march stops this close to the surface (m)
};

}  // namespace beeline::sim
