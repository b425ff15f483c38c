#include "beeline/remap/generate.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/remap/table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace beeline;

constexpr double pi = 3.14159265358979323846;
constexpr int raw_w = 1280;
constexpr int raw_h = 960;

// ---- Reference geometry, written again from geometry.md in plain double ----

struct Mat3 {
  double m[3][3];
};

Mat3 mat(const Eigen::Matrix<double, 3, 3>& e) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = e(i, j);
  return r;
}

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) r.m[i][j] += a.m[i][l] * b.m[l][j];
  return r;
}

struct RefCamera {
  double fu, fv, u0, v0, k[5];
  Mat3 body_cam;  // camera -> body, mounting times correction
};

RefCamera ref_camera(const RemapCamera& c) {
  RefCamera r{};
  r.fu = c.model.fu;
  r.fv = c.model.fv;
  r.u0 = c.model.u0;
  r.v0 = c.model.v0;
  for (int i = 0; i < 5; ++i) r.k[i] = c.model.k[i];
  r.body_cam = mul(mat(c.R_body_cam), mat(c.R_corr));
  return r;
}

// Output position (c, k), continuous, to raw pixel (u, v): psi_c = psi_min +
// (c + 1/2) dpsi, r_k = r_max (k + 1/2) / H, f = [r, sin psi, cos psi],
// ray_cam = M^T f, theta = atan2(|xy|, z), phi = atan2(y, x),
// d = k1 t + k2 t^3 + k3 t^5 + k4 t^7 + k5 t^9, u = fu d cos phi + u0.
void ref_project(const RefCamera& cam, const RemapParams& p, double c, double k, double& u, double& v) {
  const double dpsi = (p.psi_max_deg - p.psi_min_deg) * pi / 180 / p.width;
  const double psi = p.psi_min_deg * pi / 180 + (c + 0.5) * dpsi;
  const double r = p.r_max * (k + 0.5) / p.height;
  const double f[3] = {r, std::sin(psi), std::cos(psi)};
  double ray[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ray[i] += cam.body_cam.m[j][i] * f[j];
  const double t = std::atan2(std::hypot(ray[0], ray[1]), ray[2]);
  const double phi = std::atan2(ray[1], ray[0]);
  const double d = cam.k[0] * t + cam.k[1] * std::pow(t, 3) + cam.k[2] * std::pow(t, 5) + cam.k[3] * std::pow(t, 7) +
                   cam.k[4] * std::pow(t, 9);
  u = cam.fu * d * std::cos(phi) + cam.u0;
  v = cam.fv * d * std::sin(phi) + cam.v0;
}

bool ref_inside(double u, double v) { return u >= 0 && u <= raw_w - 1 && v >= 0 && v <= raw_h - 1; }

double ref_bilinear(const std::vector<std::uint8_t>& img, int stride, double u, double v) {
  u = std::clamp(u, 0.0, double(raw_w - 1));
  v = std::clamp(v, 0.0, double(raw_h - 1));
  const int x = std::min(int(std::floor(u)), raw_w - 2), y = std::min(int(std::floor(v)), raw_h - 2);
  const double a = u - x, b = v - y;
  auto p = [&](int xx, int yy) { return double(img[std::size_t(yy) * std::size_t(stride) + std::size_t(xx)]); };
  return (1 - a) * (1 - b) * p(x, y) + a * (1 - b) * p(x + 1, y) + (1 - a) * b * p(x, y + 1) + a * b * p(x + 1, y + 1);
}

// ---- Cameras and tables ----

KannalaBrandt<double> fisheye_model() {
  return KannalaBrandt<double>::from_opencv_fisheye(300, 300, 639.5, 479.5, -0.01, 0.045, -0.043, 0.008);
}

RemapCamera camera(const Eigen::Matrix<double, 3, 3>& mount, const KannalaBrandt<double>& m = fisheye_model()) {
  RemapCamera c;
  c.model = m;
  c.raw_width = raw_w;
  c.raw_height = raw_h;
  c.R_body_cam = mount;
  return c;
}

// A table in std::vectors, sized with remap_table_tap_count().
struct VecTable {
  std::vector<std::uint8_t> code;
  std::vector<std::uint32_t> rows;
  std::vector<RemapTap> taps;
  RemapTableView view;
};

std::unique_ptr<VecTable> make_table(const RemapCamera& cam, const RemapParams& p) {
  auto t = std::make_unique<VecTable>();
  std::size_t n = 0;
  EXPECT_EQ(remap_table_tap_count(cam, p, n), Status::ok);
  t->code.resize(std::size_t(p.width) * std::size_t(p.height));
  t->rows.resize(std::size_t(p.height) + 1);
  t->taps.resize(std::max<std::size_t>(n, 1));
  const RemapTableBuffer buf{t->code.data(), t->code.size(), t->rows.data(), t->rows.size(), t->taps.data(), n};
  EXPECT_EQ(generate_remap_table(cam, p, buf, t->view), Status::ok);
  EXPECT_EQ(t->view.num_taps(), n);
  return t;
}

RemapParams single_tap() {
  RemapParams p;
  p.max_taps_per_axis = 1;
  return p;
}

Eigen::Matrix<double, 3, 3> small_rotation() {
  // About 1.5 degrees about a skew axis (Rodrigues).
  Eigen::Matrix<double, 3, 1> a(0.3, -0.8, 0.5);
  a.normalize();
  const double ang = 1.5 * pi / 180;
  Eigen::Matrix<double, 3, 3> K;
  K << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return Eigen::Matrix<double, 3, 3>::Identity() + std::sin(ang) * K + (1 - std::cos(ang)) * K * K;
}

double tap_u(const RemapTap& t) { return t.x + t.fx / 128.0; }
double tap_v(const RemapTap& t) { return t.y + t.fy / 128.0; }

// Every tap against the reference projection of its sub-position (clamped to
// the image as the generator promises); the codes' unmapped pixels against the
// reference's out-of-image centres. Returns the number of mapped pixels.
int check_geometry(const RemapCamera& cam, const RemapParams& p, const VecTable& t) {
  const RefCamera rc = ref_camera(cam);
  const double tol = 1.0 / 256 + 1e-9;
  int mapped = 0;
  double worst = 0;
  std::size_t idx = 0;
  for (int k = 0; k < p.height; ++k) {
    EXPECT_EQ(t.rows[std::size_t(k)], idx);
    for (int c = 0; c < p.width; ++c) {
      const std::uint8_t code = t.code[std::size_t(k) * std::size_t(p.width) + std::size_t(c)];
      double u, v;
      ref_project(rc, p, c, k, u, v);
      if (!ref_inside(u, v)) {
        EXPECT_EQ(code, remap_unmapped) << c << "," << k;
        continue;
      }
      EXPECT_NE(code, remap_unmapped) << c << "," << k;
      if (code == remap_unmapped) continue;
      ++mapped;
      const int nc = 1 << (code & 3), nk = 1 << ((code >> 2) & 3);
      EXPECT_LE(nc, p.max_taps_per_axis);
      EXPECT_LE(nk, p.max_taps_per_axis);
      for (int j = 0; j < nk; ++j) {
        for (int i = 0; i < nc; ++i) {
          double ut, vt;
          ref_project(rc, p, c + (i + 0.5) / nc - 0.5, k + (j + 0.5) / nk - 0.5, ut, vt);
          ut = std::clamp(ut, 0.0, double(raw_w - 1));
          vt = std::clamp(vt, 0.0, double(raw_h - 1));
          const RemapTap& tp = t.taps[idx++];
          EXPECT_LE(tp.x, raw_w - 2);
          EXPECT_LE(tp.y, raw_h - 2);
          EXPECT_LE(tp.fx, 128);
          EXPECT_LE(tp.fy, 128);
          worst = std::max(worst, std::max(std::fabs(tap_u(tp) - ut), std::fabs(tap_v(tp) - vt)));
        }
      }
    }
  }
  EXPECT_EQ(t.rows[std::size_t(p.height)], idx);
  EXPECT_LE(worst, tol);
  return mapped;
}

// ---- Table format ----

TEST(RemapTable, Format) {
  static_assert(sizeof(RemapTap) == 6);
  EXPECT_EQ(remap_code(2, 1), 0x06);
  EXPECT_EQ(remap_code_taps(remap_code(3, 3)), 64u);
  EXPECT_EQ(remap_code_taps(remap_unmapped), 0u);
  EXPECT_TRUE(remap_code_valid(0x0F));
  EXPECT_FALSE(remap_code_valid(0x10));
  EXPECT_EQ(remap_table_bytes(200, 288, 1000), 200u * 288u + 289u * 4u + 6000u);
  EXPECT_EQ((RemapTableStorage<4, 3, 10>::bytes()), 12u + 16u + 60u);
}

// ---- Generation: geometry ----

TEST(RemapGenerate, SingleTapPositionsUpright) {
  const RemapCamera cam = camera(mounting_upright());
  const RemapParams p = single_tap();
  const auto t = make_table(cam, p);
  EXPECT_EQ(t->view.num_taps(), std::uint32_t(check_geometry(cam, p, *t)));
  EXPECT_GT(t->view.num_taps(), 0u);
}

TEST(RemapGenerate, SingleTapPositionsUpsideDown) {
  const RemapCamera cam = camera(mounting_upside_down());
  const RemapParams p = single_tap();
  const auto t = make_table(cam, p);
  EXPECT_EQ(t->view.num_taps(), std::uint32_t(check_geometry(cam, p, *t)));
}

TEST(RemapGenerate, UprightAndUpsideDownMirrorEachOther) {
  // Upside down is the upright camera rotated 180 degrees about its axis:
  // the same body ray lands point-symmetric about the principal point.
  const RemapParams p = single_tap();
  const auto a = make_table(camera(mounting_upright()), p);
  const auto b = make_table(camera(mounting_upside_down()), p);
  ASSERT_EQ(a->view.num_taps(), b->view.num_taps());
  for (std::size_t i = 0; i < a->taps.size(); ++i) {
    EXPECT_NEAR(tap_u(a->taps[i]) - 639.5, 639.5 - tap_u(b->taps[i]), 1.0 / 128 + 1e-9);
    EXPECT_NEAR(tap_v(a->taps[i]) - 479.5, 479.5 - tap_v(b->taps[i]), 1.0 / 128 + 1e-9);
  }
}

TEST(RemapGenerate, MultiTapPositions) {
  for (const auto& mount : {mounting_upright(), mounting_upside_down()}) {
    const RemapCamera cam = camera(mount);
    const RemapParams p;  // Table 1, up to 4 x 4 taps
    const auto t = make_table(cam, p);
    check_geometry(cam, p, *t);
    // The outer ring (k = 0, alpha near 90 degrees) is several raw pixels
    // across; the inner ring (near r_max) is less than one.
    const std::uint8_t outer = t->code[std::size_t(p.width / 2)];
    const std::uint8_t inner = t->code[std::size_t(p.height - 1) * std::size_t(p.width) + std::size_t(p.width / 2)];
    EXPECT_EQ(remap_code_log2_c(outer), 2);
    EXPECT_GE(remap_code_log2_k(outer), 1);
    EXPECT_EQ(inner, 0);
  }
}

TEST(RemapGenerate, CorrectionRotation) {
  RemapCamera cam = camera(mounting_upright());
  cam.R_corr = small_rotation();
  const RemapParams p;
  const auto t = make_table(cam, p);
  check_geometry(cam, p, *t);  // the reference applies (R_body_cam R_corr)^T
  // Same as folding the correction into the mounting.
  RemapCamera folded = camera(mounting_upright() * small_rotation());
  const auto t2 = make_table(folded, p);
  ASSERT_EQ(t->taps.size(), t2->taps.size());
  EXPECT_EQ(t->code, t2->code);
  int differ = 0;
  for (std::size_t i = 0; i < t->taps.size(); ++i) {
    differ += std::abs(int(t->taps[i].x) * 128 + t->taps[i].fx - (int(t2->taps[i].x) * 128 + t2->taps[i].fx)) > 1;
  }
  EXPECT_EQ(differ, 0);
}

TEST(RemapGenerate, UnmappedOutsideImage) {
  // Equidistant, m = 350 px: at 90 degrees the image circle (550 px) leaves
  // the 960 px high frame, so the bottom of the outer rows is unmapped.
  const double k[5] = {1, 0, 0, 0, 0};
  const RemapCamera cam = camera(mounting_upright(), KannalaBrandt<double>(350, 350, 639.5, 479.5, k));
  const RemapParams p;
  const auto t = make_table(cam, p);
  const int mapped = check_geometry(cam, p, *t);
  EXPECT_LT(mapped, p.width * p.height);
  EXPECT_EQ(t->code[std::size_t(p.width / 2)], remap_unmapped);  // k = 0, psi = 0: straight down
}

TEST(RemapGenerate, UnmappedBeyondThetaMax) {
  // d' = 1 - 0.6 theta^2 > 0 only below 74 degrees: rows whose angle from
  // the axis, atan2(1, r_k), exceeds it are unmapped (upright mounting:
  // the body axis is the camera axis).
  const double k[5] = {1, -0.2, 0, 0, 0};
  const KannalaBrandt<double> m(300, 300, 639.5, 479.5, k);
  const RemapCamera cam = camera(mounting_upright(), m);
  const RemapParams p = single_tap();
  const auto t = make_table(cam, p);
  int beyond = 0;
  for (int kk = 0; kk < p.height; ++kk) {
    const double alpha = std::atan2(1.0, p.r_max * (kk + 0.5) / p.height);
    for (int c = 0; c < p.width; ++c) {
      const std::uint8_t code = t->code[std::size_t(kk) * std::size_t(p.width) + std::size_t(c)];
      if (alpha > m.theta_max()) {
        EXPECT_EQ(code, remap_unmapped);
        ++beyond;
      } else {
        EXPECT_EQ(code, 0);
      }
    }
  }
  EXPECT_GT(beyond, 0);
}

TEST(RemapGenerate, ReferenceConfigurationSize) {
  // Table 1 from a 1280 x 960 equidistant fisheye with m = 300 px (rig.md).
  const double k[5] = {1, 0, 0, 0, 0};
  const RemapCamera cam = camera(mounting_upright(), KannalaBrandt<double>(300, 300, 639.5, 479.5, k));
  for (int max_taps : {1, 2, 4, 8}) {
    RemapParams p;
    p.max_taps_per_axis = max_taps;
    std::size_t n = 0;
    ASSERT_EQ(remap_table_tap_count(cam, p, n), Status::ok);
    const std::size_t bytes = remap_table_bytes(p.width, p.height, n);
    std::printf("[ remap    ] 200x288 from 1280x960, m=300, max %d taps/axis: %zu taps, %.3f taps/pixel, %zu bytes\n",
                max_taps, n, double(n) / (p.width * p.height), bytes);
    RecordProperty("taps_max" + std::to_string(max_taps), std::to_string(n));
    RecordProperty("bytes_max" + std::to_string(max_taps), std::to_string(bytes));
  }
  // Static storage, sized for it.
  RemapParams p;
  std::size_t n = 0;
  ASSERT_EQ(remap_table_tap_count(cam, p, n), Status::ok);
  using Storage = RemapTableStorage<200, 288, 400000>;
  ASSERT_LE(n, Storage::max_taps);
  auto s = std::make_unique<Storage>();
  ASSERT_EQ(generate_remap_table(cam, p, *s), Status::ok);
  EXPECT_EQ(s->view().num_taps(), n);
  EXPECT_EQ(validate_remap_table(s->view()), Status::ok);
}

// ---- Kernel ----

std::vector<std::uint8_t> noise_image(int stride, unsigned seed) {
  std::vector<std::uint8_t> img(std::size_t(stride) * raw_h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> g(0, 255);
  for (auto& px : img) px = std::uint8_t(g(rng));
  return img;
}

// Smooth texture: a few gratings, gradients below 30 grey levels per pixel.
std::vector<std::uint8_t> textured_image(int stride) {
  std::vector<std::uint8_t> img(std::size_t(stride) * raw_h, 0);
  for (int y = 0; y < raw_h; ++y)
    for (int x = 0; x < raw_w; ++x) {
      const double s = 128 + 50 * std::sin(x * 0.21 + 0.5 * std::sin(y * 0.05)) + 40 * std::cos(y * 0.17 - x * 0.03) +
                       20 * std::sin((x + y) * 0.11);
      img[std::size_t(y) * std::size_t(stride) + std::size_t(x)] = std::uint8_t(std::lround(std::clamp(s, 0.0, 255.0)));
    }
  return img;
}

// The exact kernel reference: the mean of the taps' bilinear values in double
// at the table's own (Q7) positions; the kernel rounds it to nearest.
void expect_matches_tap_reference(const VecTable& t, const std::vector<std::uint8_t>& raw, int stride,
                                  const std::vector<std::uint8_t>& out) {
  const RemapTableView& v = t.view;
  double worst = 0;
  std::size_t idx = 0;
  for (int k = 0; k < v.height; ++k)
    for (int c = 0; c < v.width; ++c) {
      const std::uint8_t code = t.code[std::size_t(k) * std::size_t(v.width) + std::size_t(c)];
      const std::uint8_t o = out[std::size_t(k) * std::size_t(v.width) + std::size_t(c)];
      if (code == remap_unmapped) {
        EXPECT_EQ(o, 0);
        continue;
      }
      const std::uint32_t n = remap_code_taps(code);
      double sum = 0;
      for (std::uint32_t i = 0; i < n; ++i, ++idx) sum += ref_bilinear(raw, stride, tap_u(t.taps[idx]), tap_v(t.taps[idx]));
      worst = std::max(worst, std::fabs(o - sum / n));
    }
  EXPECT_LE(worst, 0.5 + 1e-9);
}

TEST(RemapKernel, SingleTapNoiseIsExactlyRoundedBilinear) {
  const int stride = raw_w + 24;
  const auto raw = noise_image(stride, 3);
  const auto t = make_table(camera(mounting_upright()), single_tap());
  std::vector<std::uint8_t> out(200 * 288, 77);
  ASSERT_EQ(remap(t->view, ImageView<const std::uint8_t>(raw.data(), raw_w, raw_h, stride), {out.data(), 200, 288}),
            Status::ok);
  expect_matches_tap_reference(*t, raw, stride, out);
}

TEST(RemapKernel, MultiTapNoiseIsExactlyRoundedMean) {
  const int stride = raw_w;
  const auto raw = noise_image(stride, 5);
  for (const auto& mount : {mounting_upright(), mounting_upside_down()}) {
    RemapParams p;
    p.max_taps_per_axis = 8;
    const auto t = make_table(camera(mount), p);
    std::vector<std::uint8_t> out(200 * 288, 77);
    ASSERT_EQ(remap(t->view, {raw.data(), raw_w, raw_h}, {out.data(), 200, 288}), Status::ok);
    expect_matches_tap_reference(*t, raw, stride, out);
  }
}

// Against bilinear at the exact (unrounded) projection. Positions are Q7, so
// the bound holds for textures whose gradients are small against 128 grey
// levels per pixel; on noise (gradients up to 255 per pixel) Q7 alone can
// move a value by up to 2 * 255 / 256, hence the bound 0.5 + 2 * 255 / 256 there
// (the kernel itself is exact at its Q7 positions: the tests above).
TEST(RemapKernel, SingleTapWithinOneGreyLevelOfExactBilinear) {
  const int stride = raw_w + 8;
  for (int kind = 0; kind < 2; ++kind) {
    const auto raw = kind == 0 ? textured_image(stride) : noise_image(stride, 9);
    for (const auto& mount : {mounting_upright(), mounting_upside_down()}) {
      const RemapCamera cam = camera(mount);
      const RemapParams p = single_tap();
      const auto t = make_table(cam, p);
      std::vector<std::uint8_t> out(200 * 288);
      ASSERT_EQ(remap(t->view, {raw.data(), raw_w, raw_h, stride}, {out.data(), 200, 288}), Status::ok);
      const RefCamera rc = ref_camera(cam);
      double worst = 0;
      for (int k = 0; k < p.height; ++k)
        for (int c = 0; c < p.width; ++c) {
          double u, v;
          ref_project(rc, p, c, k, u, v);
          if (!ref_inside(u, v)) continue;
          worst = std::max(worst, std::fabs(out[std::size_t(k) * 200 + std::size_t(c)] - ref_bilinear(raw, stride, u, v)));
        }
      const bool upright = mount(1, 0) > 0;
      std::printf("[ remap    ] single tap vs exact bilinear, %s image, %s: max |diff| %.3f grey levels\n",
                  kind == 0 ? "textured" : "noise", upright ? "upright" : "upside down", worst);
      if (kind == 0) {
        EXPECT_LE(worst, 1.0);
      } else {
        EXPECT_LE(worst, 0.5 + 2 * 255.0 / 256 + 1e-9);
      }
      RecordProperty(std::string(kind == 0 ? "max_diff_textured_" : "max_diff_noise_") +
                         (upright ? "upright" : "upside_down"),
                     std::to_string(worst));
    }
  }
}

TEST(RemapKernel, RowsInStripsEqualWholeImage) {
  const auto raw = noise_image(raw_w, 13);
  const auto t = make_table(camera(mounting_upright()), RemapParams{});
  std::vector<std::uint8_t> whole(200 * 288), strips(200 * 288, 1);
  ASSERT_EQ(remap(t->view, {raw.data(), raw_w, raw_h}, {whole.data(), 200, 288}), Status::ok);
  for (int k = 0; k < 288; k += 7)
    ASSERT_EQ(remap_rows(t->view, {raw.data(), raw_w, raw_h}, {strips.data(), 200, 288}, k, std::min(k + 7, 288)),
              Status::ok);
  EXPECT_EQ(whole, strips);
  // An empty range writes nothing.
  std::vector<std::uint8_t> untouched(200 * 288, 9);
  EXPECT_EQ(remap_rows(t->view, {raw.data(), raw_w, raw_h}, {untouched.data(), 200, 288}, 5, 5), Status::ok);
  EXPECT_TRUE(std::all_of(untouched.begin(), untouched.end(), [](std::uint8_t x) { return x == 9; }));
}

TEST(RemapKernel, ConstantImageStaysConstant) {
  // Weights of every tap sum to exactly 2^14: no bias from the fixed point.
  std::vector<std::uint8_t> raw(std::size_t(raw_w) * raw_h, 200);
  RemapParams p;
  p.max_taps_per_axis = 8;
  const auto t = make_table(camera(mounting_upright()), p);
  std::vector<std::uint8_t> out(200 * 288);
  ASSERT_EQ(remap(t->view, {raw.data(), raw_w, raw_h}, {out.data(), 200, 288}), Status::ok);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i], t->code[i] == remap_unmapped ? 0 : 200);
}

// ---- Anti-aliasing ----

TEST(RemapAntiAliasing, MultiTapIsCloserToAreaAverage) {
  // A fine grating (periods 3.1 and 3.7 raw pixels): the outer ring of the
  // remapped image covers several periods per pixel and a single tap aliases.
  std::vector<std::uint8_t> raw(std::size_t(raw_w) * raw_h);
  for (int y = 0; y < raw_h; ++y)
    for (int x = 0; x < raw_w; ++x)
      raw[std::size_t(y) * raw_w + std::size_t(x)] = std::uint8_t(std::lround(
          128 + 60 * std::sin(2 * pi * x / 3.1) + 60 * std::sin(2 * pi * y / 3.7)));

  for (const auto& mount : {mounting_upright(), mounting_upside_down()}) {
    const RemapCamera cam = camera(mount);
    RemapParams p1 = single_tap();
    RemapParams p4;  // Table 1: up to 4 x 4 taps
    const auto t1 = make_table(cam, p1);
    const auto t4 = make_table(cam, p4);
    std::vector<std::uint8_t> o1(200 * 288), o4(200 * 288);
    ASSERT_EQ(remap(t1->view, {raw.data(), raw_w, raw_h}, {o1.data(), 200, 288}), Status::ok);
    ASSERT_EQ(remap(t4->view, {raw.data(), raw_w, raw_h}, {o4.data(), 200, 288}), Status::ok);

    // Reference: the mean of 16 x 16 double bilinear samples spread over the
    // output pixel's area, each projected exactly.
    const RefCamera rc = ref_camera(cam);
    constexpr int ss = 16;
    double e1 = 0, e4 = 0, e1_outer = 0, e4_outer = 0;
    int n = 0, n_outer = 0;
    for (int k = 0; k < p1.height; ++k)
      for (int c = 0; c < p1.width; ++c) {
        const std::size_t i = std::size_t(k) * 200 + std::size_t(c);
        if (t1->code[i] == remap_unmapped) continue;
        double sum = 0;
        for (int b = 0; b < ss; ++b)
          for (int a = 0; a < ss; ++a) {
            double u, v;
            ref_project(rc, p1, c + (a + 0.5) / ss - 0.5, k + (b + 0.5) / ss - 0.5, u, v);
            sum += ref_bilinear(raw, raw_w, u, v);
          }
        const double ref = sum / (ss * ss);
        const double d1 = std::fabs(o1[i] - ref), d4 = std::fabs(o4[i] - ref);
        e1 += d1;
        e4 += d4;
        ++n;
        if (k < p1.height / 4) {
          e1_outer += d1;
          e4_outer += d4;
          ++n_outer;
        }
      }
    ASSERT_GT(n, 0);
    e1 /= n;
    e4 /= n;
    e1_outer /= n_outer;
    e4_outer /= n_outer;
    const bool upright = mount(1, 0) > 0;
    std::printf("[ remap    ] %s: MAE vs %dx%d area average: single tap %.2f, up to 4x4 taps %.2f grey levels "
                "(outer quarter of rows: %.2f vs %.2f); %lu vs %lu taps\n",
                upright ? "upright" : "upside down", ss, ss, e1, e4, e1_outer, e4_outer,
                static_cast<unsigned long>(t1->view.num_taps()), static_cast<unsigned long>(t4->view.num_taps()));
    const std::string tag = upright ? "upright_" : "upside_down_";
    RecordProperty(tag + "mae_single_tap", std::to_string(e1));
    RecordProperty(tag + "mae_multi_tap", std::to_string(e4));
    RecordProperty(tag + "mae_single_tap_outer", std::to_string(e1_outer));
    RecordProperty(tag + "mae_multi_tap_outer", std::to_string(e4_outer));
    EXPECT_LT(e4, 0.5 * e1);
    EXPECT_LT(e4_outer, 0.5 * e1_outer);
  }
}

// ---- Bad input ----

TEST(RemapKernel, BadInput) {
  const auto t = make_table(camera(mounting_upright()), single_tap());
  std::vector<std::uint8_t> raw(std::size_t(raw_w) * raw_h, 10), out(200 * 288);
  const ImageView<const std::uint8_t> r(raw.data(), raw_w, raw_h);
  const ImageView<std::uint8_t> o(out.data(), 200, 288);
  RemapTableView v = t->view;
  EXPECT_EQ(remap(v, r, o), Status::ok);

  RemapTableView nv = v;
  nv.taps = nullptr;
  EXPECT_EQ(remap(nv, r, o), Status::null_buffer);
  nv = v;
  nv.row_start = nullptr;
  EXPECT_EQ(remap(nv, r, o), Status::null_buffer);
  nv = v;
  nv.pixel_code = nullptr;
  EXPECT_EQ(remap(nv, r, o), Status::null_buffer);
  EXPECT_EQ(remap(v, {nullptr, raw_w, raw_h}, o), Status::null_buffer);
  EXPECT_EQ(remap(v, r, {nullptr, 200, 288}), Status::null_buffer);
  EXPECT_EQ(remap(v, {raw.data(), 0, raw_h}, o), Status::zero_size);
  EXPECT_EQ(remap(v, r, {out.data(), 200, 0}), Status::zero_size);
  EXPECT_EQ(remap(v, {raw.data(), raw_w, raw_h, raw_w - 1}, o), Status::stride_too_small);
  EXPECT_EQ(remap(v, r, {out.data(), 200, 288, 100}), Status::stride_too_small);
  EXPECT_EQ(remap(v, {raw.data(), 640, 480}, o), Status::table_mismatch);
  EXPECT_EQ(remap(v, r, {out.data(), 100, 288}), Status::table_mismatch);
  EXPECT_EQ(remap(v, r, {out.data(), 200, 287}), Status::table_mismatch);
  EXPECT_EQ(remap_rows(v, r, o, -1, 10), Status::bad_parameter);
  EXPECT_EQ(remap_rows(v, r, o, 10, 9), Status::bad_parameter);
  EXPECT_EQ(remap_rows(v, r, o, 0, 289), Status::bad_parameter);
}

TEST(RemapKernel, CorruptTablesAreCaught) {
  const auto good = make_table(camera(mounting_upright()), RemapParams{});
  std::vector<std::uint8_t> raw(std::size_t(raw_w) * raw_h, 10), out(200 * 288);
  const ImageView<const std::uint8_t> r(raw.data(), raw_w, raw_h);
  const ImageView<std::uint8_t> o(out.data(), 200, 288);
  ASSERT_EQ(validate_remap_table(good->view), Status::ok);
  ASSERT_EQ(validate_remap_table(good->view, good->taps.size()), Status::ok);
  EXPECT_EQ(validate_remap_table(good->view, good->taps.size() - 1), Status::too_large);

  auto expect_corrupt = [&](auto&& corrupt) {
    VecTable t = *good;
    t.view.pixel_code = t.code.data();
    t.view.row_start = t.rows.data();
    t.view.taps = t.taps.data();
    corrupt(t);
    EXPECT_EQ(validate_remap_table(t.view), Status::table_corrupt);
    EXPECT_EQ(remap(t.view, r, o), Status::table_corrupt);
  };
  const std::size_t last = good->taps.size() - 1;
  expect_corrupt([](VecTable& t) { t.taps[0].x = raw_w - 1; });              // reads past the last column
  expect_corrupt([](VecTable& t) { t.taps[5].y = raw_h - 1; });              // reads past the last row
  expect_corrupt([last](VecTable& t) { t.taps[last].x = 60000; });
  expect_corrupt([](VecTable& t) { t.code[3] = 0x10; });                     // not a code
  expect_corrupt([](VecTable& t) { t.code[0] = std::uint8_t(t.code[0] + 1); });  // claims more taps than the row has
  expect_corrupt([](VecTable& t) { t.rows[100] = t.rows[101] + 1; });        // row_start decreasing
  expect_corrupt([](VecTable& t) { t.rows[288] = t.rows[287] - 1; });        // total short of the last row
  // Weights above 128 cannot address memory: only validation reports them.
  VecTable t = *good;
  t.view.taps = t.taps.data();
  t.taps[7].fx = 200;
  EXPECT_EQ(validate_remap_table(t.view), Status::table_corrupt);
  // Raw image too small for bilinear taps.
  RemapTableView tiny = good->view;
  tiny.raw_width = 1;
  EXPECT_EQ(remap(tiny, {raw.data(), 1, raw_h}, o), Status::table_corrupt);
}

TEST(RemapGenerate, BadParameters) {
  const RemapCamera cam = camera(mounting_upright());
  std::size_t n = 0;
  auto bad = [&](auto&& change, Status expected) {
    RemapParams p;
    change(p);
    EXPECT_EQ(remap_table_tap_count(cam, p, n), expected);
  };
  bad([](RemapParams& p) { p.width = 0; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.height = -3; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.r_max = 0; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.r_max = -1; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.r_max = std::nan(""); }, Status::bad_parameter);
  bad([](RemapParams& p) { p.psi_max_deg = p.psi_min_deg; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.psi_max_deg = -120; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.psi_max_deg = 300; }, Status::bad_parameter);  // more than a turn
  bad([](RemapParams& p) { p.max_taps_per_axis = 0; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.max_taps_per_axis = 3; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.max_taps_per_axis = 16; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.tap_spacing_px = 0; }, Status::bad_parameter);
  bad([](RemapParams& p) { p.width = 100000; p.height = 100000; }, Status::too_large);

  const RemapParams p;
  RemapCamera c = cam;
  c.raw_width = 0;
  EXPECT_EQ(remap_table_tap_count(c, p, n), Status::zero_size);
  c.raw_width = 1;
  EXPECT_EQ(remap_table_tap_count(c, p, n), Status::bad_parameter);
  c.raw_width = 70000;
  EXPECT_EQ(remap_table_tap_count(c, p, n), Status::too_large);
  c = cam;
  c.R_body_cam(0, 0) = 0.5;  // not a rotation
  EXPECT_EQ(remap_table_tap_count(c, p, n), Status::bad_parameter);
  c = cam;
  c.R_corr = -Eigen::Matrix<double, 3, 3>::Identity();  // a reflection
  EXPECT_EQ(remap_table_tap_count(c, p, n), Status::bad_parameter);
  c = cam;
  c.model.fu = 0;
  EXPECT_EQ(remap_table_tap_count(c, p, n), Status::bad_parameter);
  c = cam;
  c.model.k[0] = -1;
  c.model.update_range();
  EXPECT_EQ(remap_table_tap_count(c, p, n), Status::bad_parameter);
}

TEST(RemapGenerate, StorageTooSmall) {
  const RemapCamera cam = camera(mounting_upright());
  const RemapParams p;
  // Too few taps.
  auto small = std::make_unique<RemapTableStorage<200, 288, 1000>>();
  EXPECT_EQ(generate_remap_table(cam, p, *small), Status::table_capacity);
  EXPECT_EQ(small->view().width, 0);
  EXPECT_EQ(validate_remap_table(small->view()), Status::zero_size);
  // Too few pixels.
  auto narrow = std::make_unique<RemapTableStorage<100, 288, 100000>>();
  EXPECT_EQ(generate_remap_table(cam, p, *narrow), Status::too_large);
  // Caller buffers.
  std::vector<std::uint8_t> code(200 * 288);
  std::vector<std::uint32_t> rows(289);
  std::vector<RemapTap> taps(1000);
  RemapTableView v;
  EXPECT_EQ(generate_remap_table(cam, p, {code.data(), code.size(), rows.data(), rows.size(), taps.data(), taps.size()}, v),
            Status::table_capacity);
  EXPECT_EQ(v.pixel_code, nullptr);
  EXPECT_EQ(generate_remap_table(cam, p, {code.data(), code.size() - 1, rows.data(), rows.size(), taps.data(), taps.size()}, v),
            Status::table_capacity);
  EXPECT_EQ(generate_remap_table(cam, p, {code.data(), code.size(), rows.data(), 288, taps.data(), taps.size()}, v),
            Status::table_capacity);
  EXPECT_EQ(generate_remap_table(cam, p, {nullptr, 0, rows.data(), rows.size(), taps.data(), taps.size()}, v),
            Status::null_buffer);
  // A smaller output image in larger storage is fine.
  RemapParams q;
  q.width = 64;
  q.height = 32;
  auto big = std::make_unique<RemapTableStorage<200, 288, 100000>>();
  ASSERT_EQ(generate_remap_table(cam, q, *big), Status::ok);
  EXPECT_EQ(big->view().width, 64);
  EXPECT_EQ(big->view().height, 32);
}

}  // namespace
