// The reference configuration shared by the benchmarks and frame_once:
// two synthetic 1280 x 960 raw fisheye frames of a textured ground plane seen
// from the coaxial rig, the remap tables of both cameras, and the remapped,
// filtered images. Desktop only (std::vector, <cmath>); not part of the library.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "beeline/camera/kannala_brandt.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/filter/scharr.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/remap/table.hpp"
#include "beeline/sim/texture.hpp"
#include "beeline/stereo/sad.hpp"

namespace bench {

constexpr int raw_w = 1280;
constexpr int raw_h = 960;
constexpr int out_w = 200;  // columns c (azimuth)
constexpr int out_h = 288;  // rows k (forward ratio, the matching axis)
constexpr int num_disp = 16;
constexpr int window = 9;
constexpr double baseline_mm = 200.0;

inline void require(beeline::Status s, const char* what) {
  if (s != beeline::Status::ok) {
    std::fprintf(stderr, "bench setup: %s failed: %s\n", what, beeline::to_string(s));
    std::exit(2);
  }
}

// The reference camera: OpenCV fisheye fx = fy = 300, centred, small k's,
// upright mounting. Both cameras share the model (a perfect rig).
inline beeline::RemapCamera reference_camera() {
  beeline::RemapCamera cam;
  cam.model = beeline::KannalaBrandt<double>::from_opencv_fisheye(300, 300, 639.5, 479.5, 0.02, -0.004, 0.0005, 0.0);
  cam.raw_width = raw_w;
  cam.raw_height = raw_h;
  cam.R_body_cam = beeline::mounting_upright();
  return cam;
}

inline beeline::RemapParams reference_params(int max_taps_per_axis) {
  beeline::RemapParams p;  // 200 x 288, psi -100..100 deg, r_max 3.5
  p.max_taps_per_axis = max_taps_per_axis;
  return p;
}

// A bilinear lookup in a mirror-tiled band-limited texture tile (so the
// ground has no seams and costs no sines per raw pixel).
class GroundTexture {
 public:
  static constexpr int n = 512;
  explicit GroundTexture(std::uint64_t seed) : tile_(beeline::sim::render_texture(seed, n, n)) {}
  double operator()(double x, double y) const noexcept {
    const double fx = std::floor(x), fy = std::floor(y);
    const double ax = x - fx, ay = y - fy;
    const long ix = static_cast<long>(fx), iy = static_cast<long>(fy);
    const double p00 = at(ix, iy), p01 = at(ix + 1, iy), p10 = at(ix, iy + 1), p11 = at(ix + 1, iy + 1);
    return (p00 * (1 - ax) + p01 * ax) * (1 - ay) + (p10 * (1 - ax) + p11 * ax) * ay;
  }

 private:
  static long mirror(long i) noexcept {
    const long period = 2L * n;
    long m = i % period;
    if (m < 0) m += period;
    return m < n ? m : period - 1 - m;
  }
  double at(long x, long y) const noexcept {
    return tile_[static_cast<std::size_t>(mirror(y)) * n + static_cast<std::size_t>(mirror(x))];
  }
  std::vector<std::uint8_t> tile_;
};

// Scene: a ground plane 2 m below the front nodal point, the rig rolled 5 deg
// and pitched 3 deg (geometry.md: n = [-sin t, cos t sin p, cos t cos p]);
// 1 texel = 2 cm; contrast fades with distance (haze), and rays that miss the
// ground see a weak sky texture by direction (disparity 0).
// Largest ground disparity: K / h ~ 16457 / 2000 ~ 8.2 px (D = 16 searches 0..15).
struct Scene {
  double height_mm = 2000.0;
  double roll = 5.0 * 3.14159265358979323846 / 180.0;
  double pitch = 3.0 * 3.14159265358979323846 / 180.0;
  double texel_mm = 20.0;
  double haze_mm = 25000.0;
  GroundTexture ground{0x5eed0001u};
  GroundTexture sky{0x5eed0002u};

  Eigen::Vector3d normal() const {
    return {-std::sin(pitch), std::cos(pitch) * std::sin(roll), std::cos(pitch) * std::cos(roll)};
  }

  // Grey level seen from body point `o` along body direction `d`.
  double shade(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const Eigen::Vector3d nrm = normal();
    const double nd = nrm.dot(d);
    const double sky_value = 190.0 + 0.25 * (sky(200.0 * std::atan2(d.y(), d.x()), 200.0 * std::atan2(-d.z(), std::hypot(d.x(), d.y()))) - 127.5);
    if (nd <= 1e-9) return sky_value;
    const double t = (height_mm - nrm.dot(o)) / nd;
    if (t <= 0) return sky_value;
    const Eigen::Vector3d p = o + t * d;
    // In-plane axes: forward projected on the plane, and n x e1.
    const Eigen::Vector3d e1 = (Eigen::Vector3d::UnitX() - nrm.x() * nrm).normalized();
    const Eigen::Vector3d e2 = nrm.cross(e1);
    const double g = ground(p.dot(e1) / texel_mm, p.dot(e2) / texel_mm);
    const double dist = t * d.norm();
    const double fog = std::exp(-dist / haze_mm);
    return fog * g + (1 - fog) * sky_value;
  }
};

// Renders one raw frame of the camera whose nodal point is at body `origin`.
inline std::vector<std::uint8_t> render_raw(const Scene& scene, const beeline::RemapCamera& cam,
                                            const Eigen::Vector3d& origin) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(cam.raw_width) * static_cast<std::size_t>(cam.raw_height), 0);
  const Eigen::Matrix3d body_from_cam = cam.R_body_cam * cam.R_corr;
  for (int v = 0; v < cam.raw_height; ++v) {
    for (int u = 0; u < cam.raw_width; ++u) {
      double x = 0, y = 0, z = 0;
      double value = 0;  // beyond the lens' range: black
      if (cam.model.unproject(u, v, x, y, z)) value = scene.shade(origin, body_from_cam * Eigen::Vector3d(x, y, z));
      img[static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.raw_width) + static_cast<std::size_t>(u)] =
          beeline::sim::texture_pixel(value);
    }
  }
  return img;
}

// A remap table in heap buffers sized by remap_table_tap_count().
struct Table {
  std::vector<std::uint8_t> code;
  std::vector<std::uint32_t> rows;
  std::vector<beeline::RemapTap> taps;
  beeline::RemapTableView view;

  Table(const beeline::RemapCamera& cam, const beeline::RemapParams& p) {
    std::size_t n = 0;
    require(beeline::remap_table_tap_count(cam, p, n), "remap_table_tap_count");
    code.resize(static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height));
    rows.resize(static_cast<std::size_t>(p.height) + 1);
    taps.resize(n);
    const beeline::RemapTableBuffer buf{code.data(), code.size(), rows.data(), rows.size(), taps.data(), taps.size()};
    require(beeline::generate_remap_table(cam, p, buf, view), "generate_remap_table");
  }
};

// The packed form of a table (remap/packed_table.hpp) for raw images of
// `stride`, in heap buffers sized by remap_packed_vectors().
struct PackedTable {
  std::vector<std::uint8_t> log2, mask;
  std::vector<std::uint32_t> rows, offset;
  std::vector<std::uint16_t> weight;
  beeline::PackedRemapTableView view;

  PackedTable(const beeline::RemapTableView& t, std::ptrdiff_t stride) {
    const std::size_t nv = beeline::remap_packed_vectors(t);
    const std::size_t groups =
        static_cast<std::size_t>(beeline::remap_packed_groups_per_row(t.width)) * static_cast<std::size_t>(t.height);
    log2.resize(groups);
    mask.resize(groups);
    rows.resize(static_cast<std::size_t>(t.height) + 1);
    offset.resize(nv * beeline::remap_packed_lanes);
    weight.resize(nv * beeline::remap_packed_lanes);
    const beeline::PackedRemapMemory m{log2.data(), mask.data(),   groups, rows.data(), rows.size(),
                                       offset.data(), weight.data(), nv};
    require(beeline::pack_remap_table(t, stride, m, &view), "pack_remap_table");
  }
};

inline beeline::ImageView<const std::uint8_t> view_of(const std::vector<std::uint8_t>& v, int w, int h) {
  return {v.data(), w, h};
}
inline beeline::ImageView<std::uint8_t> view_of(std::vector<std::uint8_t>& v, int w, int h) { return {v.data(), w, h}; }

using Matcher = beeline::SadMatcher<out_w, num_disp>;

// Everything one reference frame needs. Build once: it renders and generates
// (about a second natively).
struct Reference {
  beeline::RemapCamera cam = reference_camera();
  Scene scene;
  std::vector<std::uint8_t> raw_front, raw_rear;
  Table table_multi{cam, reference_params(4)};   // the anti-aliasing default
  Table table_single{cam, reference_params(1)};  // one tap per pixel
  PackedTable packed_multi{table_multi.view, raw_w};  // the same, packed for raw rows of raw_w bytes
  PackedTable packed_single{table_single.view, raw_w};
  // Stage outputs (also inputs of the next stage's standalone benchmark).
  std::vector<std::uint8_t> rem_front, rem_rear, grad_front, grad_rear;
  std::vector<beeline::disparity_q4> disparity;

  Reference()
      : raw_front(render_raw(scene, cam, Eigen::Vector3d::Zero())),
        raw_rear(render_raw(scene, cam, Eigen::Vector3d(-baseline_mm, 0, 0))),
        rem_front(static_cast<std::size_t>(out_w) * out_h),
        rem_rear(rem_front.size()),
        grad_front(rem_front.size()),
        grad_rear(rem_front.size()),
        disparity(rem_front.size()) {
    require(beeline::remap(table_multi.view, view_of(raw_front, raw_w, raw_h), view_of(rem_front, out_w, out_h)), "remap");
    require(beeline::remap(table_multi.view, view_of(raw_rear, raw_w, raw_h), view_of(rem_rear, out_w, out_h)), "remap");
    require(beeline::scharr_u8(view_of(rem_front, out_w, out_h), view_of(grad_front, out_w, out_h)), "scharr_u8");
    require(beeline::scharr_u8(view_of(rem_rear, out_w, out_h), view_of(grad_rear, out_w, out_h)), "scharr_u8");
  }
};

inline beeline::MatchParams match_params(bool lr_check) {
  beeline::MatchParams p;
  p.window = window;
  p.num_disparities = num_disp;
  p.lr_check = lr_check;
  return p;
}

}  // namespace bench
