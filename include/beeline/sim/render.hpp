// Ray-cast renderer of RAW fisheye frames for the coaxial rig, and the
// ground truth in the remapped layout (desktop only: heap, double).
//
// Each raw pixel (u, v) of a camera is cast as n x n rays (supersampling),
// at (u + (i + 1/2)/n - 1/2, v + (j + 1/2)/n - 1/2): unprojected through the
// camera's Kannala-Brandt model, taken to the body frame by the camera's
// orientation R_body_cam * R_corr (RemapCamera's convention: R_corr is the
// rear camera's calibration error), then to the world by
// R = R_y(theta) R_x(phi) (geometry.md), from the camera's nodal point: the
// front camera at the body origin, the rear one at (-b, 0, 0). The pixel is
// the mean of its rays' radiances (rays beyond the model's field of view
// count as black), times the camera's gain, optionally blurred (Gaussian)
// and with Gaussian sensor noise (Box-Muller on splitmix64), then rounded
// and saturated to 8 bits.
//
// The camera-frame rays do not depend on the pose: a RayBundle holds them
// once per camera model, so rendering a frame is one rotation and one scene
// query per ray.
//
// Ground truth (render_truth): for every remapped pixel (c, k) of a
// RemapParams layout, the ray f = [r_k, sin psi_c, cos psi_c] from the front
// camera's nodal point; since f's radial part is unit, the hit is P = rho f
// with rho the radial distance, and the disparity is K / rho with
// K = b H / r_max. NaN where nothing is hit.
// The local ground plane of a frame is given two ways:
//   - the scene's ground plane under the pose (Scene::ground_plane: the floor,
//     or the terrain's tangent plane vertically below the aircraft), and
//   - the plane an exact disparity-space fit finds: the closed-form least
//     squares fit of geometry.md, (sum f f^T) p = sum f / rho, over the
//     remapped pixels whose ray hits the ground, i.e. what a plane fit of
//     perfect disparities reports. For flat ground both are the pose.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>
// Bare-metal libstdc++ (newlib, no gthreads: the Cortex-M unit image) has
// no std::thread; there every band renders on the calling thread.
#if !defined(__GLIBCXX__) || defined(_GLIBCXX_HAS_GTHREADS)
#include <thread>
#define BEELINE_SIM_HAS_THREADS 1
#else
#define BEELINE_SIM_HAS_THREADS 0
#endif

#include <Eigen/Core>

#include "beeline/camera/kannala_brandt.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/sim/scene.hpp"
#include "beeline/sim/texture.hpp"

namespace beeline::sim {

// The camera-frame unit rays of every sample of every raw pixel of one camera
// model, and each pixel's sample spacing (rad) for anti-aliasing.
struct RayBundle {
  int width = 0;
  int height = 0;
  int samples = 1;           // n: n x n rays per pixel
  std::vector<float> rays;   // 3 per ray; rays of pixel (u, v) at ((v W + u) n^2 + j n + i) * 3; NaN: no ray
  std::vector<float> spread;  // per pixel: angle between neighbouring samples, rad

  bool empty() const noexcept { return rays.empty(); }
};

inline RayBundle make_ray_bundle(const KannalaBrandt<double>& model, int width, int height, int samples) {
  RayBundle b;
  if (width <= 0 || height <= 0 || samples < 1) return b;
  b.width = width;
  b.height = height;
  b.samples = samples;
  const std::size_t n2 = static_cast<std::size_t>(samples) * static_cast<std::size_t>(samples);
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  b.rays.assign(pixels * n2 * 3, std::numeric_limits<float>::quiet_NaN());
  b.spread.assign(pixels, 0.0f);
  const double inv_n = 1.0 / samples;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t pix = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
      float* out = b.rays.data() + pix * n2 * 3;
      for (int j = 0; j < samples; ++j) {
        for (int i = 0; i < samples; ++i, out += 3) {
          double x = 0, y = 0, z = 0;
          if (!model.unproject(u + (i + 0.5) * inv_n - 0.5, v + (j + 0.5) * inv_n - 0.5, x, y, z)) continue;
          out[0] = static_cast<float>(x);
          out[1] = static_cast<float>(y);
          out[2] = static_cast<float>(z);
        }
      }
      // Pixel spacing: the larger angle to the next pixel along u and v.
      double c[3], a[3], d[3];
      if (model.unproject(u, v, c[0], c[1], c[2])) {
        double ang = 0.0;
        if (model.unproject(u + 1.0, v, a[0], a[1], a[2]))
          ang = std::max(ang, std::acos(std::clamp(c[0] * a[0] + c[1] * a[1] + c[2] * a[2], -1.0, 1.0)));
        if (model.unproject(u, v + 1.0, d[0], d[1], d[2]))
          ang = std::max(ang, std::acos(std::clamp(c[0] * d[0] + c[1] * d[1] + c[2] * d[2], -1.0, 1.0)));
        b.spread[pix] = static_cast<float>(ang * inv_n);
      }
    }
  }
  return b;
}

// The rig as the renderer sees it: two cameras (RemapCamera: model, raw size,
// mounting, correction) and the baseline. The rear camera's R_corr is the
// rotation it is actually mounted with relative to its nominal mounting
// (a calibration error if the remap does not know it).
struct RenderRig {
  RemapCamera front;
  RemapCamera rear;
  double baseline_m = 0.2;
};

// An upright equidistant fisheye of the given size (rig.md's example at
// 1280 x 960: f = 300 px, no distortion), f scaled with the height
// (f = 300 height / 960) so that 90 degrees from the axis (d = 471 px at 960)
// lands just inside the short side; principal point at the image centre.
inline RemapCamera default_fisheye(int width = 1280, int height = 960) {
  RemapCamera c;
  const double f = 300.0 * height / 960.0;
  c.model = KannalaBrandt<double>::from_opencv_fisheye(f, f, 0.5 * (width - 1), 0.5 * (height - 1), 0, 0, 0, 0);
  c.raw_width = width;
  c.raw_height = height;
  c.R_body_cam = mounting_upright();
  return c;
}

inline RenderRig default_rig(int width = 1280, int height = 960, double baseline_m = 0.2) {
  RenderRig r;
  r.front = default_fisheye(width, height);
  r.rear = r.front;
  r.baseline_m = baseline_m;
  return r;
}

// A small rotation from roll/pitch/yaw-like angles about the camera's own
// x, y, z axes (rad): R_x(a) R_y(b) R_z(c). For R_corr.
inline Eigen::Matrix<double, 3, 3> small_rotation(double ax, double ay, double az) {
  Eigen::Matrix<double, 3, 3> rx, ry, rz;
  rx << 1, 0, 0, 0, std::cos(ax), -std::sin(ax), 0, std::sin(ax), std::cos(ax);
  ry << std::cos(ay), 0, std::sin(ay), 0, 1, 0, -std::sin(ay), 0, std::cos(ay);
  rz << std::cos(az), -std::sin(az), 0, std::sin(az), std::cos(az), 0, 0, 0, 1;
  return rx * ry * rz;
}

struct RenderOptions {
  double gain_front = 1.0;   // radiance multipliers (a gain difference between the cameras)
  double gain_rear = 1.0;
  double blur_sigma_px = 0.0;  // Gaussian blur of the raw frame, 0: none
  double noise_sigma = 0.0;    // Gaussian sensor noise, grey levels, 0: none
  std::uint64_t noise_seed = 1;
  int threads = 1;  // rows of the frame split over this many std::threads (1: the calling thread only)
  // Optional: one byte per raw pixel (row-major, the camera's raw size);
  // pixels marked 0 are not cast and stay black (e.g. those no remap tap
  // reads). nullptr: every pixel.
  const std::uint8_t* mask = nullptr;
};

namespace render_detail {

inline Rot3 rot3(const Eigen::Matrix<double, 3, 3>& m) noexcept {
  Rot3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = m(i, j);
  return r;
}

// Separable Gaussian blur of a float image, borders replicated.
inline void gaussian_blur(std::vector<double>& img, int w, int h, double sigma) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  if (radius < 1) return;
  std::vector<double> k(static_cast<std::size_t>(2 * radius + 1));
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) sum += k[static_cast<std::size_t>(i + radius)] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& x : k) x /= sum;
  std::vector<double> tmp(img.size());
  const auto at = [w](int x, int y) { return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x); };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int i = -radius; i <= radius; ++i) s += k[static_cast<std::size_t>(i + radius)] * img[at(std::clamp(x + i, 0, w - 1), y)];
      tmp[at(x, y)] = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int i = -radius; i <= radius; ++i) s += k[static_cast<std::size_t>(i + radius)] * tmp[at(x, std::clamp(y + i, 0, h - 1))];
      img[at(x, y)] = s;
    }
}

// Standard normal deviates, Box-Muller on splitmix64 (deterministic everywhere
// up to libm's last ulp).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) noexcept : rng_(seed) {}
  double next() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    constexpr double two_pi = 6.283185307179586476925286766559;
    const double u1 = 1.0 - rng_.uniform();  // (0, 1]
    const double u2 = rng_.uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(two_pi * u2);
    has_spare_ = true;
    return r * std::cos(two_pi * u2);
  }

 private:
  SplitMix64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace render_detail

// Renders one camera's raw frame: `bundle` must be this camera's model at
// its raw size. `offset_body`: the camera's nodal point in the body frame.
// Returns false (and leaves `out`) if the pose is impossible in the scene.
inline bool render_camera(const Scene& scene, const RenderPose& pose, const RemapCamera& cam, const RayBundle& bundle,
                          const Vec3& offset_body, double gain, const RenderOptions& opt, std::uint64_t noise_stream,
                          std::vector<std::uint8_t>& out) {
  Vec3 origin_front;
  if (!scene.origin(pose, origin_front)) return false;
  if (bundle.width != cam.raw_width || bundle.height != cam.raw_height) return false;
  const Rot3 wb = body_to_world(pose.roll_rad, pose.pitch_rad);
  const Rot3 m = wb * render_detail::rot3(cam.R_body_cam * cam.R_corr);
  const Vec3 o = origin_front + wb * offset_body;
  const int w = bundle.width;
  const int h = bundle.height;
  const std::size_t n2 = static_cast<std::size_t>(bundle.samples) * static_cast<std::size_t>(bundle.samples);
  const double inv_n2 = 1.0 / static_cast<double>(n2);
  std::vector<double> img(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  // Pixels [p0, p1): independent of each other (the scene is read-only), so
  // bands of rows can be rendered on separate threads.
  const auto band = [&](std::size_t p0, std::size_t p1) {
    const float* ray = bundle.rays.data() + p0 * n2 * 3;
    for (std::size_t pix = p0; pix < p1; ++pix) {
      if (opt.mask != nullptr && opt.mask[pix] == 0) {
        img[pix] = 0.0;
        ray += n2 * 3;
        continue;
      }
      const double spread = bundle.spread[pix];
      double sum = 0.0;
      for (std::size_t s = 0; s < n2; ++s, ray += 3) {
        if (std::isnan(ray[0])) continue;
        const Vec3 d = m * Vec3{ray[0], ray[1], ray[2]};
        Hit hit;
        if (scene.intersect(o, d, hit)) sum += scene.radiance(hit, d, spread);
      }
      img[pix] = gain * sum * inv_n2;
    }
  };
  const int threads = BEELINE_SIM_HAS_THREADS ? std::clamp(opt.threads, 1, std::max(1, h)) : 1;
  if (threads == 1) {
    band(0, img.size());
  } else {
    // Interleaved bands of 8 rows, so that sky and ground rows share out evenly.
    const int rows_per_band = 8;
    const int bands = (h + rows_per_band - 1) / rows_per_band;
    const auto worker = [&](int first) {
      for (int b = first; b < bands; b += threads) {
        const int r0 = b * rows_per_band, r1 = std::min(h, r0 + rows_per_band);
        band(static_cast<std::size_t>(r0) * static_cast<std::size_t>(w), static_cast<std::size_t>(r1) * static_cast<std::size_t>(w));
      }
    };
#if BEELINE_SIM_HAS_THREADS
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads - 1));
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
    worker(0);
    for (std::thread& th : pool) th.join();
#else
    worker(0);
#endif
  }
  if (opt.blur_sigma_px > 0.0) render_detail::gaussian_blur(img, w, h, opt.blur_sigma_px);
  out.resize(img.size());
  if (opt.noise_sigma > 0.0) {
    render_detail::Gaussian g(opt.noise_seed * 0x9E3779B97F4A7C15ull + noise_stream);
    for (std::size_t i = 0; i < img.size(); ++i) {
      if (opt.mask != nullptr && opt.mask[i] == 0) {
        out[i] = 0;  // not rendered: no noise drawn either
        continue;
      }
      out[i] = texture_pixel(img[i] + opt.noise_sigma * g.next());
    }
  } else {
    for (std::size_t i = 0; i < img.size(); ++i) out[i] = texture_pixel(img[i]);
  }
  return true;
}

// Renders front and rear frames of a rig, with ray bundles made once
// (construct once, render many poses). Both cameras share one bundle when
// their models and sizes are equal.
class StereoRenderer {
 public:
  StereoRenderer(const RenderRig& rig, int samples) : rig_(rig) {
    front_ = make_ray_bundle(rig.front.model, rig.front.raw_width, rig.front.raw_height, samples);
    if (!same_model(rig.front, rig.rear))
      rear_ = make_ray_bundle(rig.rear.model, rig.rear.raw_width, rig.rear.raw_height, samples);
  }

  const RenderRig& rig() const noexcept { return rig_; }
  const RayBundle& bundle() const noexcept { return front_; }

  bool render(const Scene& scene, const RenderPose& pose, const RenderOptions& opt, std::vector<std::uint8_t>& front,
              std::vector<std::uint8_t>& rear) const {
    if (!render_camera(scene, pose, rig_.front, front_, {0, 0, 0}, opt.gain_front, opt, 0, front)) return false;
    const RayBundle& rb = rear_.empty() ? front_ : rear_;
    return render_camera(scene, pose, rig_.rear, rb, {-rig_.baseline_m, 0, 0}, opt.gain_rear, opt, 1, rear);
  }

 private:
  static bool same_model(const RemapCamera& a, const RemapCamera& b) noexcept {
    if (a.raw_width != b.raw_width || a.raw_height != b.raw_height) return false;
    if (a.model.fu != b.model.fu || a.model.fv != b.model.fv || a.model.u0 != b.model.u0 || a.model.v0 != b.model.v0)
      return false;
    for (int i = 0; i < 5; ++i)
      if (a.model.k[i] != b.model.k[i]) return false;
    return true;
  }

  RenderRig rig_;
  RayBundle front_;
  RayBundle rear_;  // empty: the front's
};

// A local ground plane seen from the body: n is the ground's down normal in
// the body frame, height the distance of the front nodal point to the plane;
// roll = atan2(n_y, n_z), pitch = asin(-n_x) (geometry.md).
struct LocalPlane {
  bool valid = false;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double height_m = 0.0;
  Vec3 normal_body;
};

inline LocalPlane local_plane_from_body(const Vec3& n_body, double height) noexcept {
  LocalPlane lp;
  const double len = norm(n_body);
  if (!(len > 0.0) || !std::isfinite(height)) return lp;
  const Vec3 n = (1.0 / len) * n_body;
  lp.valid = true;
  lp.normal_body = n;
  lp.height_m = height;
  lp.roll_rad = std::atan2(n.y, n.z);
  lp.pitch_rad = std::asin(std::clamp(-n.x, -1.0, 1.0));
  return lp;
}

// The scene's ground plane under the pose, in the body frame.
inline LocalPlane scene_local_plane(const Scene& scene, const RenderPose& pose) noexcept {
  Vec3 o;
  if (!scene.origin(pose, o)) return {};
  const WorldPlane wp = scene.ground_plane(pose);
  const Rot3 bw = body_to_world(pose.roll_rad, pose.pitch_rad).transposed();
  return local_plane_from_body(bw * wp.normal, wp.offset - dot(wp.normal, o));
}

struct TruthMaps {
  int width = 0;
  int height = 0;
  double k_m_px = 0.0;          // K = b H / r_max
  std::vector<float> range;      // rho (m), NaN: no hit
  std::vector<float> disparity;  // K / rho (px), NaN: no hit
  std::vector<std::uint8_t> ground;  // 1 where the hit is the ground
  LocalPlane scene_plane;  // Scene::ground_plane under the pose
  LocalPlane fit_plane;    // exact disparity-space fit over the ground pixels (of rows < fit_rows)
  std::size_t ground_pixels = 0;  // ground pixels in the fit
};

// The remapped pixel's body ray f = [r_k, sin psi_c, cos psi_c] (geometry.md).
inline Vec3 remap_ray(const RemapParams& p, int c, int k) noexcept {
  constexpr double deg = 3.14159265358979323846 / 180.0;
  const double dpsi = (p.psi_max_deg - p.psi_min_deg) * deg / p.width;
  const double psi = p.psi_min_deg * deg + (c + 0.5) * dpsi;
  const double r = p.r_max * (k + 0.5) / p.height;
  return {r, std::sin(psi), std::cos(psi)};
}

// fit_rows: the fit uses rows 0 .. fit_rows - 1, the near field a caller's
// fit is restricted to (-1: every row); the maps always cover every row.
inline bool render_truth(const Scene& scene, const RenderPose& pose, const RemapParams& p, double baseline_m,
                         TruthMaps& t, int fit_rows = -1) {
  Vec3 o;
  if (!scene.origin(pose, o) || p.width <= 0 || p.height <= 0 || !(p.r_max > 0.0)) return false;
  const Rot3 wb = body_to_world(pose.roll_rad, pose.pitch_rad);
  t.width = p.width;
  t.height = p.height;
  t.k_m_px = baseline_m * p.height / p.r_max;
  const std::size_t n = static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  t.range.assign(n, nan);
  t.disparity.assign(n, nan);
  t.ground.assign(n, 0);
  // Normal equations of the disparity-space fit: A p = b, A = sum f f^T, b = sum f / rho.
  double A[3][3] = {};
  double b[3] = {};
  t.ground_pixels = 0;
  for (int k = 0; k < p.height; ++k) {
    for (int c = 0; c < p.width; ++c) {
      const Vec3 f = remap_ray(p, c, k);
      Hit hit;
      if (!scene.intersect(o, wb * f, hit)) continue;
      const std::size_t i = static_cast<std::size_t>(k) * static_cast<std::size_t>(p.width) + static_cast<std::size_t>(c);
      t.range[i] = static_cast<float>(hit.t);
      t.disparity[i] = static_cast<float>(t.k_m_px / hit.t);
      if (!scene.is_ground(hit.surface)) continue;
      t.ground[i] = 1;
      if (fit_rows >= 0 && k >= fit_rows) continue;
      ++t.ground_pixels;
      const double fv[3] = {f.x, f.y, f.z};
      for (int a = 0; a < 3; ++a) {
        b[a] += fv[a] / hit.t;
        for (int e = 0; e < 3; ++e) A[a][e] += fv[a] * fv[e];
      }
    }
  }
  t.scene_plane = scene_local_plane(scene, pose);
  t.fit_plane = {};
  if (t.ground_pixels >= 3) {
    // Cramer's rule on the symmetric 3 x 3 system.
    const auto det3 = [](const double m[3][3]) {
      return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
             m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    const double det = det3(A);
    if (std::fabs(det) > 1e-12) {
      double q[3];
      for (int col = 0; col < 3; ++col) {
        double m[3][3];
        for (int r = 0; r < 3; ++r)
          for (int e = 0; e < 3; ++e) m[r][e] = e == col ? b[r] : A[r][e];
        q[col] = det3(m) / det;
      }
      const Vec3 pv{q[0], q[1], q[2]};
      const double len = norm(pv);
      if (len > 0.0) t.fit_plane = local_plane_from_body(pv, 1.0 / len);
    }
  }
  return true;
}

}  // namespace beeline::sim
