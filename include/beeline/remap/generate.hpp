// Remap table generation for one camera: the geometry.md mirror evaluated once
// per output pixel through the camera's Kannala-Brandt model, with area
// anti-aliasing. Double precision, for start-up or offline use; the kernel
// (remap.hpp) does not need this header.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "beeline/camera/kannala_brandt.hpp"
#include "beeline/core/fixed_point.hpp"
#include "beeline/core/status.hpp"
#include "beeline/remap/table.hpp"

namespace beeline {

// The remapped image (geometry.md). Defaults: the chapter's Table 1.
struct RemapParams {
  int width = 200;              // columns c, azimuth psi
  int height = 288;             // rows k, forward ratio r
  double psi_min_deg = -100;    // psi_c = psi_min + (c + 1/2) dpsi, from down (+z) towards right (+y)
  double psi_max_deg = 100;
  double r_max = 3.5;           // r_k = r_max (k + 1/2) / height
  int max_taps_per_axis = 4;    // 1, 2, 4 or 8
  double tap_spacing_px = 1.5;  // largest raw distance between neighbouring taps before adding taps
};

// One camera as the generator sees it.
// A body ray f goes to the camera frame as
//   ray_cam = (R_body_cam * R_corr)^T f = R_corr^T R_body_cam^T f,
// so R_corr is a rotation in the camera's own frame: the camera's actual
// orientation in the body is R_body_cam * R_corr. It is the stereo-calibration
// correction of chapter 3.2 (identity for a perfect rig). For a Kalibr rear
// camera with rotation R_10 in T_cn_cnm1 and the front camera's mounting,
// R_body_cam = R_body_cam0 and R_corr = R_10^T.
struct RemapCamera {
  KannalaBrandt<double> model;
  int raw_width = 0;
  int raw_height = 0;
  Eigen::Matrix<double, 3, 3> R_body_cam = Eigen::Matrix<double, 3, 3>::Identity();  // camera -> body
  Eigen::Matrix<double, 3, 3> R_corr = Eigen::Matrix<double, 3, 3>::Identity();
};

// Mountings of rig.md (camera x, y, z -> body).
inline Eigen::Matrix<double, 3, 3> mounting_upright() noexcept {
  Eigen::Matrix<double, 3, 3> r;
  r << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  return r;
}
inline Eigen::Matrix<double, 3, 3> mounting_upside_down() noexcept {
  Eigen::Matrix<double, 3, 3> r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return r;
}

// A caller's buffers to generate into (e.g. std::vector on a host tool that
// writes tables for flashing); RemapTableStorage wraps its arrays in one.
struct RemapTableBuffer {
  std::uint8_t* pixel_code = nullptr;  // capacity >= width * height
  std::size_t code_capacity = 0;
  std::uint32_t* row_start = nullptr;  // capacity >= height + 1
  std::size_t row_capacity = 0;
  RemapTap* taps = nullptr;
  std::size_t tap_capacity = 0;
};

namespace detail {

// Output grid position (continuous c, k; centres at integers) to raw pixels.
class RemapGeometry {
 public:
  RemapGeometry(const RemapCamera& cam, const RemapParams& p) noexcept
      : model_(cam.model),
        cam_from_body_((cam.R_body_cam * cam.R_corr).transpose()),
        psi0_(p.psi_min_deg * deg),
        dpsi_((p.psi_max_deg - p.psi_min_deg) * deg / p.width),
        dr_(p.r_max / p.height),
        umax_(cam.raw_width - 1),
        vmax_(cam.raw_height - 1) {}

  bool project(double c, double k, double& u, double& v) const noexcept {
    const double psi = psi0_ + (c + 0.5) * dpsi_;
    const double r = dr_ * (k + 0.5);
    const Eigen::Matrix<double, 3, 1> f(r, std::sin(psi), std::cos(psi));
    const Eigen::Matrix<double, 3, 1> ray = cam_from_body_ * f;
    return model_.project(ray.x(), ray.y(), ray.z(), u, v);
  }
  bool inside(double u, double v) const noexcept { return u >= 0 && u <= umax_ && v >= 0 && v <= vmax_; }
  double umax() const noexcept { return umax_; }
  double vmax() const noexcept { return vmax_; }

 private:
  static constexpr double deg = 3.14159265358979323846 / 180.0;
  const KannalaBrandt<double>& model_;
  Eigen::Matrix<double, 3, 3> cam_from_body_;
  double psi0_, dpsi_, dr_, umax_, vmax_;
};

inline bool finite_positive(double x) noexcept { return std::isfinite(x) && x > 0; }

inline bool is_rotation(const Eigen::Matrix<double, 3, 3>& r) noexcept {
  if (!r.allFinite()) return false;
  const double orth = (r.transpose() * r - Eigen::Matrix<double, 3, 3>::Identity()).cwiseAbs().maxCoeff();
  // Written out: determinant() would pull in <Eigen/LU>.
  const double det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) - r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                     r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
  return orth < 1e-6 && std::fabs(det - 1.0) < 1e-6;
}

inline Status check_remap_inputs(const RemapCamera& cam, const RemapParams& p) noexcept {
  if (p.width <= 0 || p.height <= 0) return Status::bad_parameter;
  if (!std::isfinite(p.psi_min_deg) || !std::isfinite(p.psi_max_deg) || !(p.psi_max_deg > p.psi_min_deg) ||
      p.psi_max_deg - p.psi_min_deg > 360.0)
    return Status::bad_parameter;
  if (!finite_positive(p.r_max) || !finite_positive(p.tap_spacing_px)) return Status::bad_parameter;
  if (p.max_taps_per_axis != 1 && p.max_taps_per_axis != 2 && p.max_taps_per_axis != 4 && p.max_taps_per_axis != 8)
    return Status::bad_parameter;
  // 64 taps per pixel at most: the tap count must fit row_start's uint32.
  if (static_cast<std::uint64_t>(p.width) * static_cast<std::uint64_t>(p.height) * 64u > 0xFFFFFFFFu)
    return Status::too_large;
  if (cam.raw_width <= 0 || cam.raw_height <= 0) return Status::zero_size;
  // Bilinear taps need 2 x 2 pixels; RemapTap coordinates are uint16.
  if (cam.raw_width < 2 || cam.raw_height < 2) return Status::bad_parameter;
  if (cam.raw_width > 65536 || cam.raw_height > 65536) return Status::too_large;
  const KannalaBrandt<double>& m = cam.model;
  if (!finite_positive(m.fu) || !finite_positive(m.fv) || !std::isfinite(m.u0) || !std::isfinite(m.v0) ||
      !(m.theta_max() > 0))
    return Status::bad_parameter;
  if (!is_rotation(cam.R_body_cam) || !is_rotation(cam.R_corr)) return Status::bad_parameter;
  return Status::ok;
}

// Smallest power of two n with n * spacing >= length, within [1, max_n]; as log2.
inline int log2_taps(double length, double spacing, int max_n) noexcept {
  int n = 1;
  int log2n = 0;
  while (n < max_n && n * spacing < length) {
    n *= 2;
    ++log2n;
  }
  return log2n;
}

// Raw distance covered by one output pixel along (dc, dk), by central
// differences of the neighbouring pixel centres, one-sided where a neighbour
// does not project; 0 (one tap) if neither does.
inline double footprint(const RemapGeometry& g, double c, double k, double dc, double dk, double u,
                        double v) noexcept {
  double ua = 0, va = 0, ub = 0, vb = 0;
  const bool a = g.project(c + dc, k + dk, ua, va);
  const bool b = g.project(c - dc, k - dk, ub, vb);
  if (a && b) return 0.5 * std::hypot(ua - ub, va - vb);
  if (a) return std::hypot(ua - u, va - v);
  if (b) return std::hypot(u - ub, v - vb);
  return 0;
}

// The code of output pixel (c, k): unmapped if its centre ray does not project
// into [0, W-1] x [0, H-1], else the taps per axis from its footprint.
inline std::uint8_t plan_pixel(const RemapGeometry& g, const RemapParams& p, int c, int k, double& u,
                               double& v) noexcept {
  const double cc = c;
  const double kk = k;
  if (!g.project(cc, kk, u, v) || !g.inside(u, v)) return remap_unmapped;
  const int lc = log2_taps(footprint(g, cc, kk, 1, 0, u, v), p.tap_spacing_px, p.max_taps_per_axis);
  const int lk = log2_taps(footprint(g, cc, kk, 0, 1, u, v), p.tap_spacing_px, p.max_taps_per_axis);
  return remap_code(lc, lk);
}

// Raw position to a tap: rounded to the nearest 1/128 px, clamped to the
// image, and split so that x <= W - 2 (the last column is x = W - 2, fx = 128).
inline std::uint32_t q7_split(double pos, double pos_max, std::uint32_t& frac) noexcept {
  const double q = std::floor(pos * remap_one + 0.5);
  const double q_max = pos_max * remap_one;
  const auto qi = static_cast<std::uint32_t>(q < 0 ? 0.0 : (q > q_max ? q_max : q));
  std::uint32_t i = qi >> remap_frac_bits;
  const auto i_max = static_cast<std::uint32_t>(pos_max) - 1u;
  if (i > i_max) i = i_max;
  frac = qi - (i << remap_frac_bits);
  return i;
}

inline RemapTap make_tap(const RemapGeometry& g, double u, double v) noexcept {
  std::uint32_t fx = 0, fy = 0;
  const std::uint32_t x = q7_split(u, g.umax(), fx);
  const std::uint32_t y = q7_split(v, g.vmax(), fy);
  return {static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::uint8_t>(fx),
          static_cast<std::uint8_t>(fy)};
}

// One pass over the output grid: counts taps, and writes the table if buf is
// given. Taps of pixel (c, k) sit at (c + (i + 1/2)/n_c - 1/2, k + (j + 1/2)/n_k - 1/2),
// j outer, each projected exactly; a tap whose ray is beyond the model's range
// (only possible at the rim) takes the centre's position.
inline Status build_remap_table(const RemapCamera& cam, const RemapParams& p, const RemapTableBuffer* buf,
                                std::size_t& num_taps) noexcept {
  num_taps = 0;
  if (Status s = check_remap_inputs(cam, p); s != Status::ok) return s;
  const RemapGeometry g(cam, p);
  std::size_t count = 0;
  for (int k = 0; k < p.height; ++k) {
    if (buf != nullptr) buf->row_start[k] = static_cast<std::uint32_t>(count);
    for (int c = 0; c < p.width; ++c) {
      double u = 0, v = 0;
      const std::uint8_t code = plan_pixel(g, p, c, k, u, v);
      if (buf != nullptr) buf->pixel_code[static_cast<std::size_t>(k) * static_cast<std::size_t>(p.width) + static_cast<std::size_t>(c)] = code;
      if (code == remap_unmapped) continue;
      const int nc = 1 << remap_code_log2_c(code);
      const int nk = 1 << remap_code_log2_k(code);
      if (buf == nullptr) {
        count += static_cast<std::size_t>(nc * nk);
        continue;
      }
      if (count + static_cast<std::size_t>(nc * nk) > buf->tap_capacity) return Status::table_capacity;
      for (int j = 0; j < nk; ++j) {
        for (int i = 0; i < nc; ++i) {
          double ut = u, vt = v;
          const double ct = c + (i + 0.5) / nc - 0.5;
          const double kt = k + (j + 0.5) / nk - 0.5;
          if (!g.project(ct, kt, ut, vt)) {
            ut = u;
            vt = v;
          }
          buf->taps[count++] = make_tap(g, ut, vt);
        }
      }
    }
  }
  if (buf != nullptr) buf->row_start[p.height] = static_cast<std::uint32_t>(count);
  num_taps = count;
  return Status::ok;
}

}  // namespace detail

// The number of taps generate_remap_table() will write, without writing, so
// that callers can size storage (remap_table_bytes() gives the memory).
// Errors: as generate_remap_table(), except those about storage.
inline Status remap_table_tap_count(const RemapCamera& cam, const RemapParams& p, std::size_t& num_taps) noexcept {
  return detail::build_remap_table(cam, p, nullptr, num_taps);
}

// Generates the table of one camera into caller buffers and returns its view
// in `table`. Errors: bad_parameter (params, camera model, rotations not
// orthonormal with det +1, raw image under 2 x 2), zero_size, too_large (raw
// image over 65536 px a side, output over 2^26 px), null_buffer,
// table_capacity (a buffer too small). On error `table` is empty and the
// buffers' contents are unspecified. The result is checked with
// validate_remap_table() before it is returned.
inline Status generate_remap_table(const RemapCamera& cam, const RemapParams& p, const RemapTableBuffer& buf,
                                   RemapTableView& table) noexcept {
  table = RemapTableView{};
  if (Status s = detail::check_remap_inputs(cam, p); s != Status::ok) return s;
  if (buf.pixel_code == nullptr || buf.row_start == nullptr || buf.taps == nullptr) return Status::null_buffer;
  if (buf.code_capacity < static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height) ||
      buf.row_capacity < static_cast<std::size_t>(p.height) + 1)
    return Status::table_capacity;
  std::size_t n = 0;
  if (Status s = detail::build_remap_table(cam, p, &buf, n); s != Status::ok) return s;
  const RemapTableView t{cam.raw_width, cam.raw_height, p.width, p.height, buf.pixel_code, buf.row_start, buf.taps};
  if (Status s = validate_remap_table(t, buf.tap_capacity); s != Status::ok) return s;
  table = t;
  return Status::ok;
}

// Generates into static storage. Output sizes above W x H give too_large,
// more taps than MaxTaps table_capacity; on error the storage's sizes are 0.
template <int W, int H, std::size_t MaxTaps>
Status generate_remap_table(const RemapCamera& cam, const RemapParams& p,
                            RemapTableStorage<W, H, MaxTaps>& storage) noexcept {
  storage.raw_width = storage.raw_height = storage.width = storage.height = 0;
  if (Status s = detail::check_remap_inputs(cam, p); s != Status::ok) return s;
  if (p.width > W || p.height > H) return Status::too_large;
  const RemapTableBuffer buf{storage.pixel_code, sizeof(storage.pixel_code), storage.row_start,
                             sizeof(storage.row_start) / sizeof(storage.row_start[0]), storage.taps, MaxTaps};
  RemapTableView t;
  if (Status s = generate_remap_table(cam, p, buf, t); s != Status::ok) return s;
  storage.raw_width = cam.raw_width;
  storage.raw_height = cam.raw_height;
  storage.width = p.width;
  storage.height = p.height;
  return Status::ok;
}

}  // namespace beeline
