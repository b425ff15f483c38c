#include "beeline/camera/kannala_brandt.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#ifdef BEELINE_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#endif

namespace {

using beeline::KannalaBrandt;

constexpr double pi = 3.14159265358979323846;

// A realistic fisheye (rig.md resolution 1280 x 960), 4-coefficient form.
template <typename T>
KannalaBrandt<T> fisheye() {
  return KannalaBrandt<T>::from_opencv_fisheye(T(300), T(300), T(639.5), T(479.5), T(-0.01), T(0.045), T(-0.043),
                                               T(0.008));
}

double angle_between(double ax, double ay, double az, double bx, double by, double bz) {
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  const double dot = ax * bx + ay * by + az * bz;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot);
}

TEST(KannalaBrandt, FromOpencvFisheyeSetsCoefficients) {
  const auto m = fisheye<double>();
  EXPECT_EQ(m.fu, 300.0);
  EXPECT_EQ(m.fv, 300.0);
  EXPECT_EQ(m.u0, 639.5);
  EXPECT_EQ(m.v0, 479.5);
  EXPECT_EQ(m.k[0], 1.0);
  EXPECT_EQ(m.k[1], -0.01);
  EXPECT_EQ(m.k[2], 0.045);
  EXPECT_EQ(m.k[3], -0.043);
  EXPECT_EQ(m.k[4], 0.008);
}

TEST(KannalaBrandt, ThetaMax) {
  // d = theta: monotonic everywhere, capped at pi.
  EXPECT_DOUBLE_EQ(KannalaBrandt<double>().theta_max(), pi);
  // d' = 1 - 0.6 theta^2 vanishes at sqrt(1 / 0.6).
  const double c[5] = {1, -0.2, 0, 0, 0};
  KannalaBrandt<double> m(300, 300, 639.5, 479.5, c);
  EXPECT_NEAR(m.theta_max(), std::sqrt(1 / 0.6), 1e-12);
  // Changing k needs update_range().
  m.k[1] = -0.1;
  m.update_range();
  EXPECT_NEAR(m.theta_max(), std::sqrt(1 / 0.3), 1e-12);
  // k1 <= 0: no valid range.
  const double bad[5] = {0, 0.1, 0, 0, 0};
  EXPECT_EQ(KannalaBrandt<double>(300, 300, 0, 0, bad).theta_max(), 0.0);
  // The realistic fisheye is monotonic well past 100 degrees.
  EXPECT_GT(fisheye<double>().theta_max(), 110 * pi / 180);
}

TEST(KannalaBrandt, ProjectRejects) {
  const double c[5] = {1, -0.2, 0, 0, 0};
  const KannalaBrandt<double> m(300, 300, 639.5, 479.5, c);
  double u = -1, v = -1;
  EXPECT_FALSE(m.project(0, 0, 0, u, v));                   // zero ray
  EXPECT_FALSE(m.project(0, 0, -1, u, v));                  // backward axis: phi undefined
  EXPECT_FALSE(m.project(std::nan(""), 0, 1, u, v));         // not finite
  const double t_in = m.theta_max() - 1e-6, t_out = m.theta_max() + 1e-6;
  EXPECT_TRUE(m.project(std::sin(t_in), 0, std::cos(t_in), u, v));
  EXPECT_FALSE(m.project(std::sin(t_out), 0, std::cos(t_out), u, v));
  EXPECT_TRUE(m.project(0, 0, 2, u, v));  // forward axis: the principal point
  EXPECT_EQ(u, 639.5);
  EXPECT_EQ(v, 479.5);
  // A pixel beyond d(theta_max) has no ray.
  double x, y, z;
  const double rim = 300 * m.distort(m.theta_max());
  EXPECT_TRUE(m.unproject(639.5 + rim - 1e-3, 479.5, x, y, z));
  EXPECT_FALSE(m.unproject(639.5 + rim + 1e-3, 479.5, x, y, z));
  EXPECT_FALSE(KannalaBrandt<double>(300, 300, 0, 0, {0, 0, 0, 0, 0}).unproject(10, 10, x, y, z));
}

TEST(KannalaBrandt, BeyondNinetyDegrees) {
  const auto m = fisheye<double>();
  const double t = 100 * pi / 180, phi = 0.3;
  double u, v, x, y, z;
  ASSERT_TRUE(m.project(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t), u, v));
  const double rd = std::hypot(u - 639.5, v - 479.5) / 300;
  EXPECT_NEAR(rd, m.distort(t), 1e-12);
  ASSERT_TRUE(m.unproject(u, v, x, y, z));
  EXPECT_LT(z, 0);
  EXPECT_NEAR(std::acos(z), t, 1e-12);
}

template <typename T>
void round_trip(double ray_tol, double px_tol) {
  const KannalaBrandt<T> m = fisheye<T>();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> th(0, 105 * pi / 180), ph(-pi, pi), scale(0.1, 10);
  double worst_ray = 0, worst_px = 0;
  for (int i = 0; i < 20000; ++i) {
    const double t = th(rng), p = ph(rng), s = scale(rng);
    const double x = s * std::sin(t) * std::cos(p), y = s * std::sin(t) * std::sin(p), z = s * std::cos(t);
    T u, v, rx, ry, rz;
    ASSERT_TRUE(m.project(static_cast<T>(x), static_cast<T>(y), static_cast<T>(z), u, v));
    ASSERT_TRUE(m.unproject(u, v, rx, ry, rz)) << "theta " << t;
    EXPECT_NEAR(double(rx) * rx + double(ry) * ry + double(rz) * rz, 1.0, 4 * ray_tol);
    worst_ray = std::max(worst_ray, angle_between(x, y, z, rx, ry, rz));
    T u2, v2;
    ASSERT_TRUE(m.project(rx, ry, rz, u2, v2));
    worst_px = std::max(worst_px, std::max(std::fabs(double(u2) - u), std::fabs(double(v2) - v)));
  }
  EXPECT_LE(worst_ray, ray_tol);
  EXPECT_LE(worst_px, px_tol);
}

TEST(KannalaBrandt, RoundTripDouble) { round_trip<double>(1e-9, 1e-7); }
TEST(KannalaBrandt, RoundTripFloat) { round_trip<float>(2e-5, 2e-3); }

// Stored reference: computed by OpenCV 4.6 cv::fisheye::projectPoints with
// K = [300 0 639.5; 0 300 479.5; 0 0 1], D = [-0.01, 0.045, -0.043, 0.008],
// rvec = tvec = 0 (printed with %.10f), so this holds without OpenCV.
TEST(KannalaBrandt, MatchesStoredOpencvFisheyeValues) {
  struct Ref {
    double x, y, z, u, v;
  };
  const Ref refs[] = {
      {0.0000, 0.0000, 1.0000, 639.5000000000, 479.5000000000},
      {0.1000, -0.0500, 1.0000, 669.3724297141, 464.5637851429},
      {0.5000, 0.3000, 1.0000, 775.2766328056, 560.9659796834},
      {-1.2000, 0.7000, 1.0000, 393.7876617153, 622.8321973327},
      {2.0000, -1.5000, 1.0000, 921.2004515136, 268.2246613648},
      {-3.0000, -4.0000, 1.0000, 403.6749652305, 165.0666203073},
      {10.0000, 2.0000, 1.0000, 1041.7264721272, 559.9452944254},
      {-0.3000, 25.0000, 1.0000, 634.4766965393, 898.1086217287},
      {40.0000, -30.0000, 1.0000, 976.6007254592, 226.6744559056},
      {0.0010, 0.0020, 3.0000, 639.5999999809, 479.6999999619},
      {-7.5000, 0.2500, 0.5000, 224.8619603871, 493.3212679871},
      {0.8000, 0.6000, 0.0500, 973.2929160061, 729.8446870046},
  };
  const auto m = fisheye<double>();
  for (const Ref& r : refs) {
    double u, v;
    ASSERT_TRUE(m.project(r.x, r.y, r.z, u, v));
    EXPECT_NEAR(u, r.u, 1e-6) << r.x << " " << r.y << " " << r.z;
    EXPECT_NEAR(v, r.v, 1e-6) << r.x << " " << r.y << " " << r.z;
  }
}

#ifdef BEELINE_HAVE_OPENCV
TEST(KannalaBrandt, MatchesOpencvFisheyeProjectPoints) {
  const auto m = fisheye<double>();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xy(-8, 8), zz(0.02, 3);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 5000; ++i) pts.emplace_back(xy(rng), xy(rng), zz(rng));
  std::vector<cv::Point2d> img;
  const cv::Matx33d K(300, 0, 639.5, 0, 300, 479.5, 0, 0, 1);
  const cv::Vec4d D(-0.01, 0.045, -0.043, 0.008);
  cv::fisheye::projectPoints(pts, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
  ASSERT_EQ(img.size(), pts.size());
  double worst = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double u, v;
    ASSERT_TRUE(m.project(pts[i].x, pts[i].y, pts[i].z, u, v));
    worst = std::max(worst, std::max(std::fabs(u - img[i].x), std::fabs(v - img[i].y)));
  }
  EXPECT_LE(worst, 1e-6);
  RecordProperty("max_abs_diff_px_vs_opencv", std::to_string(worst));
}
#endif

}  // namespace
