// The calibration readers on real files: a Kalibr camera-IMU chain and a
// Basalt kb4 calibration in BEELINE_DATA_DIR/calib (compile definition; the
// environment variable of the same name overrides it). Each value is compared
// with the same file read a second way (yaml-cpp or nlohmann::json directly,
// Eigen's transforms), and the projection with the tools' formula.
#include "beeline/io/calibration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#ifndef BEELINE_DATA_DIR
#define BEELINE_DATA_DIR ""
#endif

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using json = nlohmann::json;

std::string calib_dir() {
  const char* env = std::getenv("BEELINE_DATA_DIR");
  return ((env && *env) ? std::string(env) : std::string(BEELINE_DATA_DIR)) + "/calib/";
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8), u = fx theta_d x / r + cx.
void tool_project(const double (&c)[8], const Vec3& p, double& u, double& v) {
  const double r = std::hypot(p.x(), p.y());
  const double t = std::atan2(r, p.z());
  const double td = t * (1 + c[4] * std::pow(t, 2) + c[5] * std::pow(t, 4) + c[6] * std::pow(t, 6) + c[7] * std::pow(t, 8));
  u = c[0] * td * p.x() / r + c[2];
  v = c[1] * td * p.y() / r + c[3];
}

void expect_projects_like(const beeline::io::CameraCalibration& cam, const double (&c)[8]) {
  int n = 0;
  for (double deg = 1; deg <= 95; deg += 7) {
    for (int i = 0; i < 16; ++i) {
      const double th = deg * 3.14159265358979323846 / 180, ph = i * 3.14159265358979323846 / 8 + 0.1;
      const Vec3 p(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      double u = 0, v = 0, ur = 0, vr = 0;
      ASSERT_TRUE(cam.model.project(p.x(), p.y(), p.z(), u, v)) << deg;
      tool_project(c, p, ur, vr);
      EXPECT_NEAR(u, ur, 1e-9);
      EXPECT_NEAR(v, vr, 1e-9);
      ++n;
    }
  }
  EXPECT_GT(n, 100);
}

Eigen::Isometry3d yaml_transform(const YAML::Node& n) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) T.linear()(i, j) = n[i][j].as<double>();
    T.translation()(i) = n[i][3].as<double>();
  }
  return T;
}

TEST(CalibData, KalibrImuCamChain) {
  const std::string path = calib_dir() + "kalibr_imucam_chain.yaml";
  const auto r = beeline::io::read_kalibr_camchain(path);
  ASSERT_TRUE(r.ok()) << r.error;
  // The second path: yaml-cpp on the file without its first line.
  std::string text = slurp(path);
  ASSERT_EQ(text.rfind("%YAML:1.0", 0), 0u);
  const YAML::Node doc = YAML::Load(text.substr(text.find('\n') + 1));
  const beeline::io::CameraCalibration* cams[2] = {&r.stereo.cam0, &r.stereo.cam1};
  for (int c = 0; c < 2; ++c) {
    const YAML::Node n = doc[c == 0 ? "cam0" : "cam1"];
    EXPECT_EQ(cams[c]->width, n["resolution"][0].as<int>());
    EXPECT_EQ(cams[c]->height, n["resolution"][1].as<int>());
    EXPECT_EQ(cams[c]->width, 512);
    EXPECT_EQ(cams[c]->height, 512);
    double k[8];
    for (int i = 0; i < 4; ++i) k[i] = n["intrinsics"][i].as<double>();
    for (int i = 0; i < 4; ++i) k[4 + i] = n["distortion_coeffs"][i].as<double>();
    EXPECT_EQ(cams[c]->model.fu, k[0]);
    EXPECT_EQ(cams[c]->model.fv, k[1]);
    EXPECT_EQ(cams[c]->model.u0, k[2]);
    EXPECT_EQ(cams[c]->model.v0, k[3]);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(cams[c]->model.k[1 + i], k[4 + i]);
    expect_projects_like(*cams[c], k);
  }
  // No T_cn_cnm1 in this file: T_c1_c0 = T_c1_imu T_c0_imu^-1.
  ASSERT_FALSE(doc["cam1"]["T_cn_cnm1"]);
  const Eigen::Isometry3d T = yaml_transform(doc["cam1"]["T_cam_imu"]) * yaml_transform(doc["cam0"]["T_cam_imu"]).inverse();
  EXPECT_LT((r.stereo.R_cam1_cam0 - T.linear()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((r.stereo.t_cam1_cam0 - T.translation()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(r.stereo.baseline(), 0.09);  // a side-by-side pair about 10 cm apart
  EXPECT_LT(r.stereo.baseline(), 0.12);
  // Side by side, so not a coaxial rig: read_rig says so, naming the key.
  const auto rig = beeline::io::read_rig(path);
  EXPECT_FALSE(rig.ok());
  EXPECT_NE(rig.error.find("cam1.T_cn_cnm1: the baseline is not along the optical axis"), std::string::npos)
      << rig.error;
  EXPECT_EQ(rig.error.find('\n'), std::string::npos);
}

TEST(CalibData, BasaltKb4) {
  const std::string path = calib_dir() + "t265_kb4_calib.json";
  const auto r = beeline::io::read_basalt_calibration(path);
  ASSERT_TRUE(r.ok()) << r.error;
  const json doc = json::parse(slurp(path));
  const json& v0 = doc.at("value0");
  const beeline::io::CameraCalibration* cams[2] = {&r.stereo.cam0, &r.stereo.cam1};
  Eigen::Isometry3d T_imu_cam[2];
  for (int c = 0; c < 2; ++c) {
    const auto i = static_cast<std::size_t>(c);
    EXPECT_EQ(cams[c]->width, 848);  // the T265's fisheye sensors
    EXPECT_EQ(cams[c]->height, 800);
    const json& in = v0.at("intrinsics").at(i).at("intrinsics");
    const double k[8] = {in.at("fx").get<double>(), in.at("fy").get<double>(), in.at("cx").get<double>(),
                         in.at("cy").get<double>(), in.at("k1").get<double>(), in.at("k2").get<double>(),
                         in.at("k3").get<double>(), in.at("k4").get<double>()};
    EXPECT_EQ(cams[c]->model.fu, k[0]);
    EXPECT_EQ(cams[c]->model.v0, k[3]);
    EXPECT_EQ(cams[c]->model.k[4], k[7]);
    expect_projects_like(*cams[c], k);
    const json& p = v0.at("T_imu_cam").at(i);
    T_imu_cam[c] = Eigen::Isometry3d::Identity();
    T_imu_cam[c].linear() = Eigen::Quaterniond(p.at("qw").get<double>(), p.at("qx").get<double>(),
                                               p.at("qy").get<double>(), p.at("qz").get<double>())
                                .normalized()
                                .toRotationMatrix();
    T_imu_cam[c].translation() = Vec3(p.at("px").get<double>(), p.at("py").get<double>(), p.at("pz").get<double>());
  }
  const Eigen::Isometry3d T = T_imu_cam[1].inverse() * T_imu_cam[0];
  EXPECT_LT((r.stereo.R_cam1_cam0 - T.linear()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((r.stereo.t_cam1_cam0 - T.translation()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(r.stereo.baseline(), 0.06);  // the T265's 64 mm baseline
  EXPECT_LT(r.stereo.baseline(), 0.07);
  const std::string e = beeline::io::check_rig(beeline::io::make_rig(r.stereo));
  EXPECT_NE(e.find("cam1.T_cn_cnm1"), std::string::npos) << e;
}

}  // namespace
