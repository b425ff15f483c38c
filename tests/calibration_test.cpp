// Calibration files: Kalibr camchain YAML, Basalt kb4 JSON, OpenCV fisheye
// FileStorage YAML and XML (and ROS camera_info), written here as those tools
// lay them out, read back, and projected against each tool's own formula
// written out independently below; the rig file of rig.md round trip; and
// every error as one line naming its key.
#ifdef BEELINE_HAVE_CALIBRATION_IO
#include "beeline/io/calibration.hpp"

#include <gtest/gtest.h>

#include "support/scratch_dir.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#ifdef BEELINE_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#endif

namespace {

namespace fs = std::filesystem;
using beeline::io::CameraCalibration;
using beeline::io::Rig;
using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

constexpr double pi = 3.14159265358979323846;

// ---- the tools' projection, written out ------------------------------------

// Kalibr's EquidistantDistortion on a pinhole, OpenCV's cv::fisheye and
// Basalt's KannalaBrandtCamera4 all project a ray as
//   theta = atan2(r, z), theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8),
//   u = fx theta_d x / r + cx,  v = fy theta_d y / r + cy.
struct ToolCamera {
  double fx, fy, cx, cy, k1, k2, k3, k4;
};

void tool_project(const ToolCamera& c, const Vec3& p, double& u, double& v) {
  const double r = std::sqrt(p.x() * p.x() + p.y() * p.y());
  const double t = std::atan2(r, p.z());
  const double t2 = t * t, t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
  const double td = t * (1.0 + c.k1 * t2 + c.k2 * t4 + c.k3 * t6 + c.k4 * t8);
  u = c.fx * td * p.x() / r + c.cx;
  v = c.fy * td * p.y() / r + c.cy;
}

// Rays from 2 to 100 degrees off the axis, all round.
std::vector<Vec3> test_rays() {
  std::vector<Vec3> rays;
  for (double deg : {2.0, 15.0, 40.0, 65.0, 85.0, 100.0}) {
    for (int i = 0; i < 12; ++i) {
      const double th = deg * pi / 180.0, ph = (i + 0.3) * pi / 6.0;
      rays.emplace_back(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    }
  }
  return rays;
}

void expect_projects_like(const CameraCalibration& cam, const ToolCamera& tool, double max_theta_deg = 100.0) {
  int n = 0;
  for (const Vec3& p : test_rays()) {
    if (std::atan2(std::hypot(p.x(), p.y()), p.z()) > max_theta_deg * pi / 180.0 + 1e-9) continue;
    double u = 0, v = 0, ur = 0, vr = 0;
    ASSERT_TRUE(cam.model.project(p.x(), p.y(), p.z(), u, v)) << p.transpose();
    tool_project(tool, p, ur, vr);
    EXPECT_NEAR(u, ur, 1e-9) << p.transpose();
    EXPECT_NEAR(v, vr, 1e-9) << p.transpose();
    ++n;
  }
  EXPECT_GT(n, 40);
}

// ---- text helpers ----------------------------------------------------------

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Kalibr (yaml.dump of a dict of floats) writes e.g. 300.0, -0.01.
std::string py_float(double v) {
  std::string s = num(v);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test text lacks: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// An error is one line, names the key, and (for read_*) starts with the path.
void expect_error(const std::string& error, const std::string& key) {
  EXPECT_FALSE(error.empty()) << "expected an error naming " << key;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_NE(error.find(key), std::string::npos) << "'" << error << "' does not name " << key;
}

Mat3 rotation(double ax, double ay, double az, double angle) {
  return Eigen::AngleAxisd(angle, Vec3(ax, ay, az).normalized()).toRotationMatrix();
}

// ---- the files, as the tools write them --------------------------------------

const ToolCamera kalibr_cam0{461.629, 460.152, 362.680, 246.049, -0.0123, 0.0045, -0.00081, 0.00012};
const ToolCamera kalibr_cam1{458.654, 457.296, 367.215, 248.375, -0.0118, 0.0039, -0.00063, 0.00009};

std::string kalibr_matrix(const Mat3& R, const Vec3& t, const char* indent) {
  std::string s;
  for (int i = 0; i < 3; ++i) {
    s += std::string(indent) + "- [" + py_float(R(i, 0)) + ", " + py_float(R(i, 1)) + ", " + py_float(R(i, 2)) + ", " +
         py_float(t(i)) + "]\n";
  }
  s += std::string(indent) + "- [0.0, 0.0, 0.0, 1.0]\n";
  return s;
}

std::string kalibr_camera(const ToolCamera& c, const char* overlaps, const char* topic) {
  return std::string("  cam_overlaps: [") + overlaps + "]\n  camera_model: pinhole\n  distortion_coeffs: [" +
         py_float(c.k1) + ", " + py_float(c.k2) + ", " + py_float(c.k3) + ", " + py_float(c.k4) +
         "]\n  distortion_model: equidistant\n  intrinsics: [" + py_float(c.fx) + ", " + py_float(c.fy) + ", " +
         py_float(c.cx) + ", " + py_float(c.cy) + "]\n  resolution: [752, 480]\n  rostopic: " + topic + "\n";
}

// Kalibr's camchain.yaml: keys sorted (yaml.dump), T_cn_cnm1 as a list of rows.
std::string kalibr_camchain(const Mat3& R, const Vec3& t) {
  return "cam0:\n" + kalibr_camera(kalibr_cam0, "1", "/cam0/image_raw") + "cam1:\n  T_cn_cnm1:\n" +
         kalibr_matrix(R, t, "  ") + kalibr_camera(kalibr_cam1, "0", "/cam1/image_raw");
}

// The coaxial rig used by most rig tests: cam1 0.2 m behind, a small correction.
const Mat3 rig_R = rotation(0.3, -0.5, 0.8, 0.004);
const Vec3 rig_t = rig_R * Vec3(0.0004, -0.0003, 0.2);  // cam1's centre at -(0.0004, -0.0003, 0.2) in cam0

std::string coaxial_camchain() { return kalibr_camchain(rig_R, rig_t); }

const ToolCamera basalt_cam0{286.75, 286.50, 423.25, 401.75, -0.0071, 0.0452, -0.0431, 0.0084};
const ToolCamera basalt_cam1{287.10, 286.80, 430.50, 398.25, -0.0090, 0.0507, -0.0481, 0.0097};

std::string basalt_pose(const Eigen::Quaterniond& q, const Vec3& p) {
  return "            {\n                \"px\": " + num(p.x()) + ",\n                \"py\": " + num(p.y()) +
         ",\n                \"pz\": " + num(p.z()) + ",\n                \"qx\": " + num(q.x()) +
         ",\n                \"qy\": " + num(q.y()) + ",\n                \"qz\": " + num(q.z()) +
         ",\n                \"qw\": " + num(q.w()) + "\n            }";
}

std::string basalt_intrinsics(const ToolCamera& c) {
  return "            {\n                \"camera_type\": \"kb4\",\n                \"intrinsics\": {\n"
         "                    \"fx\": " +
         num(c.fx) + ",\n                    \"fy\": " + num(c.fy) + ",\n                    \"cx\": " + num(c.cx) +
         ",\n                    \"cy\": " + num(c.cy) + ",\n                    \"k1\": " + num(c.k1) +
         ",\n                    \"k2\": " + num(c.k2) + ",\n                    \"k3\": " + num(c.k3) +
         ",\n                    \"k4\": " + num(c.k4) + "\n                }\n            }";
}

const Eigen::Quaterniond basalt_q0 = Eigen::Quaterniond(rotation(0.1, 0.2, 1.0, 3.1)).normalized();
const Eigen::Quaterniond basalt_q1 = Eigen::Quaterniond(rotation(0.12, 0.18, 1.0, 3.12)).normalized();
const Vec3 basalt_p0(0.0118, 0.0014, 0.0063);
const Vec3 basalt_p1(-0.0515, 0.0009, 0.0067);

// Basalt's calibration.json (cereal): value0 with T_imu_cam, intrinsics, resolution, IMU fields.
std::string basalt_json() {
  return "{\n    \"value0\": {\n        \"T_imu_cam\": [\n" + basalt_pose(basalt_q0, basalt_p0) + ",\n" +
         basalt_pose(basalt_q1, basalt_p1) + "\n        ],\n        \"intrinsics\": [\n" +
         basalt_intrinsics(basalt_cam0) + ",\n" + basalt_intrinsics(basalt_cam1) +
         "\n        ],\n        \"resolution\": [\n            [\n                848,\n                800\n"
         "            ],\n            [\n                848,\n                800\n            ]\n        ],\n"
         "        \"calib_accel_bias\": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],\n"
         "        \"calib_gyro_bias\": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],\n"
         "        \"imu_update_rate\": 200.0,\n        \"accel_noise_std\": [0.008, 0.008, 0.008],\n"
         "        \"gyro_noise_std\": [0.002, 0.002, 0.002],\n        \"cam_time_offset_ns\": 0,\n"
         "        \"vignette\": []\n    }\n}\n";
}

const ToolCamera ocv_cam{320.25, 319.75, 641.5, 478.25, 0.0213, -0.0057, 0.00081, -0.00011};

// cv::FileStorage YAML as cv::fisheye users save it ("%.16e" numbers, 0. for zero).
std::string ocv_number(double v) {
  if (v == 0) return "0.";
  if (v == 1) return "1.";
  char b[40];
  std::snprintf(b, sizeof b, "%.16e", v);
  return b;
}

std::string ocv_yaml(const char* kname = "K", const char* dname = "D") {
  const ToolCamera& c = ocv_cam;
  return std::string("%YAML:1.0\n---\nimage_width: 1280\nimage_height: 960\n") + kname +
         ": !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " + ocv_number(c.fx) + ", 0., " +
         ocv_number(c.cx) + ", 0.,\n       " + ocv_number(c.fy) + ", " + ocv_number(c.cy) + ", 0., 0., 1. ]\n" +
         dname + ": !!opencv-matrix\n   rows: 4\n   cols: 1\n   dt: d\n   data: [ " + ocv_number(c.k1) + ", " +
         ocv_number(c.k2) + ",\n       " + ocv_number(c.k3) + ", " + ocv_number(c.k4) + " ]\n";
}

std::string ocv_xml(const char* kname = "K", const char* dname = "D") {
  const ToolCamera& c = ocv_cam;
  return std::string("<?xml version=\"1.0\"?>\n<opencv_storage>\n<image_width>1280</image_width>\n"
                     "<image_height>960</image_height>\n<") +
         kname + " type_id=\"opencv-matrix\">\n  <rows>3</rows>\n  <cols>3</cols>\n  <dt>d</dt>\n  <data>\n    " +
         ocv_number(c.fx) + " 0. " + ocv_number(c.cx) + " 0.\n    " + ocv_number(c.fy) + " " + ocv_number(c.cy) +
         " 0. 0. 1.</data></" + kname + ">\n<" + dname +
         " type_id=\"opencv-matrix\">\n  <rows>4</rows>\n  <cols>1</cols>\n  <dt>d</dt>\n  <data>\n    " +
         ocv_number(c.k1) + " " + ocv_number(c.k2) + "\n    " + ocv_number(c.k3) + " " + ocv_number(c.k4) +
         "</data></" + dname + ">\n</opencv_storage>\n";
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class Calibration : public beeline_test::ScratchDirTest {
 protected:
  std::string write(const char* name, const std::string& text) const { return write_raw(name, text); }
};

void expect_model(const CameraCalibration& c, const ToolCamera& t, int w, int h) {
  EXPECT_EQ(c.width, w);
  EXPECT_EQ(c.height, h);
  EXPECT_EQ(c.model.fu, t.fx);
  EXPECT_EQ(c.model.fv, t.fy);
  EXPECT_EQ(c.model.u0, t.cx);
  EXPECT_EQ(c.model.v0, t.cy);
  EXPECT_EQ(c.model.k[0], 1.0);
  EXPECT_EQ(c.model.k[1], t.k1);
  EXPECT_EQ(c.model.k[2], t.k2);
  EXPECT_EQ(c.model.k[3], t.k3);
  EXPECT_EQ(c.model.k[4], t.k4);
}

// ---- Kalibr ----------------------------------------------------------------

TEST_F(Calibration, KalibrCamchainReadsAndProjectsLikeKalibr) {
  const Mat3 R = rotation(0.0, 1.0, 0.1, 0.02);
  const Vec3 t(-0.1101, 0.0004, -0.0007);  // a side-by-side pair: fine for the camchain reader
  const auto r = beeline::io::read_kalibr_camchain(write("camchain.yaml", kalibr_camchain(R, t)));
  ASSERT_TRUE(r.ok()) << r.error;
  expect_model(r.stereo.cam0, kalibr_cam0, 752, 480);
  expect_model(r.stereo.cam1, kalibr_cam1, 752, 480);
  EXPECT_LT((r.stereo.R_cam1_cam0 - R).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((r.stereo.t_cam1_cam0 - t).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(r.stereo.baseline(), t.norm(), 1e-15);
  expect_projects_like(r.stereo.cam0, kalibr_cam0);
  expect_projects_like(r.stereo.cam1, kalibr_cam1);
}

TEST_F(Calibration, KalibrOpenCvDirectiveAndImuCamChain) {
  // camchain-imucam.yaml without T_cn_cnm1 (as some tools write it), with the
  // %YAML:1.0 line: the relative pose comes from both T_cam_imu.
  const Mat3 Ra = rotation(1, 0.2, -0.3, 1.9), Rb = rotation(0.9, 0.25, -0.3, 1.93);
  const Vec3 ta(0.047, -0.047, -0.068), tb(-0.054, -0.046, -0.071);
  std::string text = "%YAML:1.0 # need to specify the file type at the top!\n\ncam0:\n  T_cam_imu:\n" +
                     kalibr_matrix(Ra, ta, "    ") + kalibr_camera(kalibr_cam0, "1", "/cam0/image_raw") +
                     "\n\ncam1:\n  T_cam_imu:\n" + kalibr_matrix(Rb, tb, "    ") +
                     kalibr_camera(kalibr_cam1, "0", "/cam1/image_raw") + "  timeshift_cam_imu: 0.0012\n";
  const auto r = beeline::io::read_kalibr_camchain(write("imucam.yaml", text));
  ASSERT_TRUE(r.ok()) << r.error;
  // T_c1_c0 = T_c1_imu T_c0_imu^-1, by Eigen's transforms.
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity(), B = Eigen::Isometry3d::Identity();
  A.linear() = Ra;
  A.translation() = ta;
  B.linear() = Rb;
  B.translation() = tb;
  const Eigen::Isometry3d T = B * A.inverse();
  EXPECT_LT((r.stereo.R_cam1_cam0 - T.linear()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((r.stereo.t_cam1_cam0 - T.translation()).cwiseAbs().maxCoeff(), 1e-14);
  expect_projects_like(r.stereo.cam1, kalibr_cam1);
}

TEST(CalibrationKalibr, Errors) {
  const std::string base = coaxial_camchain();
  ASSERT_TRUE(beeline::io::parse_kalibr_camchain(base).ok());
  const auto err = [](const std::string& text) { return beeline::io::parse_kalibr_camchain(text).error; };
  EXPECT_EQ(err(replaced(base, "distortion_model: equidistant\n  intrinsics: [458", "distortion_model: radtan\n  intrinsics: [458")),
            "cam1.distortion_model: 'radtan' is not supported (need equidistant)");
  expect_error(err(replaced(base, "camera_model: pinhole", "camera_model: omni")), "cam0.camera_model");
  expect_error(err(replaced(base, "  camera_model: pinhole\n", "")), "cam0.camera_model");
  expect_error(err(replaced(base, "cam1:", "cam2:")), "cam1");
  expect_error(err(replaced(base, "intrinsics: [461.629", "intrinsics: [1.0, 461.629")), "cam0.intrinsics");
  expect_error(err(replaced(base, "intrinsics: [461.629", "intrinsics: [nope")), "cam0.intrinsics[0]");
  expect_error(err(replaced(base, "distortion_coeffs: [-0.0123,", "distortion_coeffs: [")), "cam0.distortion_coeffs");
  expect_error(err(replaced(base, "resolution: [752, 480]", "resolution: [752.5, 480]")), "cam0.resolution");
  expect_error(err(replaced(base, "resolution: [752, 480]", "resolution: [0, 480]")), "cam0.resolution");
  expect_error(err(replaced(base, "resolution: [752, 480]", "resolution: [200, 100]")), "cam0.intrinsics");  // pp outside
  expect_error(err(replaced(base, "  - [0.0, 0.0, 0.0, 1.0]\n", "")), "cam1.T_cn_cnm1");
  expect_error(err(replaced(base, "  - [0.0, 0.0, 0.0, 1.0]\n", "  - [0.0, 0.0, 1.0, 1.0]\n")), "cam1.T_cn_cnm1");
  expect_error(err(replaced(base, "  T_cn_cnm1:\n", "  T_other:\n")), "cam1.T_cn_cnm1");
  expect_error(err("cam0: [1, 2\n"), "line");
  expect_error(err("- a\n- b\n"), "mapping");
  expect_error(beeline::io::read_kalibr_camchain("/nonexistent/camchain.yaml").error, "/nonexistent/camchain.yaml");
}

// ---- Basalt ----------------------------------------------------------------

TEST_F(Calibration, BasaltKb4ReadsAndProjectsLikeBasalt) {
  const auto r = beeline::io::read_basalt_calibration(write("calibration.json", basalt_json()));
  ASSERT_TRUE(r.ok()) << r.error;
  expect_model(r.stereo.cam0, basalt_cam0, 848, 800);
  expect_model(r.stereo.cam1, basalt_cam1, 848, 800);
  // T_c1_c0 = T_imu_c1^-1 T_imu_c0, by Eigen's quaternions and transforms.
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity(), B = Eigen::Isometry3d::Identity();
  A.linear() = basalt_q0.toRotationMatrix();
  A.translation() = basalt_p0;
  B.linear() = basalt_q1.toRotationMatrix();
  B.translation() = basalt_p1;
  const Eigen::Isometry3d T = B.inverse() * A;
  EXPECT_LT((r.stereo.R_cam1_cam0 - T.linear()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((r.stereo.t_cam1_cam0 - T.translation()).cwiseAbs().maxCoeff(), 1e-14);
  expect_projects_like(r.stereo.cam0, basalt_cam0);
  expect_projects_like(r.stereo.cam1, basalt_cam1);
}

TEST(CalibrationBasalt, Errors) {
  const std::string base = basalt_json();
  ASSERT_TRUE(beeline::io::parse_basalt_calibration(base).ok());
  const auto err = [](const std::string& text) { return beeline::io::parse_basalt_calibration(text).error; };
  const std::string second_type = "\"camera_type\": \"kb4\",\n                \"intrinsics\": {\n                    \"fx\": " + num(basalt_cam1.fx);
  EXPECT_EQ(err(replaced(base, second_type, replaced(second_type, "kb4", "ds"))),
            "value0.intrinsics[1].camera_type: 'ds' is not supported (need kb4)");
  expect_error(err(replaced(base, "\"k3\": " + num(basalt_cam0.k3) + ",", "")), "value0.intrinsics[0].intrinsics.k3");
  expect_error(err(replaced(base, "\"fx\": " + num(basalt_cam0.fx), "\"fx\": \"big\"")),
               "value0.intrinsics[0].intrinsics.fx");
  expect_error(err(replaced(base, ",\n            [\n                848,\n                800\n            ]\n        ]",
                            "\n        ]")),
               "value0.resolution");
  expect_error(err(replaced(base, "\"qw\": " + num(basalt_q1.w()), "\"qw\": 2.0")), "value0.T_imu_cam[1]");
  expect_error(err(replaced(base, "\"value0\"", "\"value1\"")), "value0");
  expect_error(err("{\"value0\": {\"intrinsics\": [}}"), "JSON");
}

// ---- OpenCV ----------------------------------------------------------------

TEST_F(Calibration, OpenCvFisheyeYamlAndXml) {
  for (const bool xml : {false, true}) {
    const auto r = beeline::io::read_opencv_fisheye(write(xml ? "fisheye.xml" : "fisheye.yml", xml ? ocv_xml() : ocv_yaml()));
    ASSERT_TRUE(r.ok()) << r.error;
    expect_model(r.camera, ocv_cam, 1280, 960);
    expect_projects_like(r.camera, ocv_cam);
  }
}

TEST(CalibrationOpenCv, KeyNamesSizesAndRosCameraInfo) {
  // OpenCV's calibration sample names (with its fisheye_model flag), no size.
  std::string text = replaced(ocv_yaml("camera_matrix", "distortion_coefficients"), "image_width: 1280\nimage_height: 960\n",
                              "fisheye_model: 1\n");
  auto r = beeline::io::parse_opencv_fisheye(text);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.camera.width, 0);
  EXPECT_EQ(r.camera.height, 0);
  expect_projects_like(r.camera, ocv_cam);
  // image_size [w, h]; named keys of a stereo file.
  text = replaced(ocv_xml("K1", "D1"), "<image_width>1280</image_width>\n<image_height>960</image_height>",
                  "<image_size>\n  1280 960</image_size>");
  r = beeline::io::parse_opencv_fisheye(text, {"K1", "D1"});
  ASSERT_TRUE(r.ok()) << r.error;
  expect_model(r.camera, ocv_cam, 1280, 960);
  expect_error(beeline::io::parse_opencv_fisheye(text).error, "K");
  // ROS camera_info YAML (camera_calibration's ost.yaml layout).
  const ToolCamera& c = ocv_cam;
  const std::string ros = "image_width: 1280\nimage_height: 960\ncamera_name: front\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                          "  data: [" + num(c.fx) + ", 0, " + num(c.cx) + ", 0, " + num(c.fy) + ", " + num(c.cy) +
                          ", 0, 0, 1]\ndistortion_model: equidistant\ndistortion_coefficients:\n  rows: 1\n  cols: 4\n"
                          "  data: [" + num(c.k1) + ", " + num(c.k2) + ", " + num(c.k3) + ", " + num(c.k4) +
                          "]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";
  r = beeline::io::parse_opencv_fisheye(ros);
  ASSERT_TRUE(r.ok()) << r.error;
  expect_model(r.camera, ocv_cam, 1280, 960);
  expect_error(beeline::io::parse_opencv_fisheye(replaced(ros, "equidistant", "plumb_bob")).error, "distortion_model");
}

TEST(CalibrationOpenCv, Errors) {
  const auto err = [](const std::string& text) { return beeline::io::parse_opencv_fisheye(text).error; };
  const std::string y = ocv_yaml(), x = ocv_xml();
  // cv::calibrateCamera's 5 radial-tangential coefficients.
  expect_error(err(replaced(replaced(y, "rows: 4", "rows: 5"), ocv_number(ocv_cam.k4) + " ]", ocv_number(ocv_cam.k4) + ", 0. ]")),
               "D: 5x1 coefficients");
  expect_error(err(replaced(x, "<rows>4</rows>", "<rows>5</rows>")), "D");  // data count disagrees
  expect_error(err(replaced(y, "K:", "Kx:")), "K");
  expect_error(err(replaced(y, "D:", "Dx:")), "D");
  expect_error(err(replaced(replaced(y, "cols: 3", "cols: 4"), "1. ]", "1., 0., 0., 0. ]")), "K");
  expect_error(err(replaced(y, "data: [ " + ocv_number(ocv_cam.fx) + ", 0.,", "data: [ " + ocv_number(ocv_cam.fx) + ", 2.,")),
               "K");  // skew
  expect_error(err(replaced(y, "image_width: 1280\n", "fisheye_model: 0\nimage_width: 1280\n")), "fisheye_model");
  expect_error(err(replaced(y, "image_height: 960\n", "")), "image_height");
  expect_error(err(replaced(y, "image_width: 1280", "image_width: 12.5")), "image_width");
  expect_error(err(replaced(y, "image_width: 1280", "image_width: 100")), "K");  // principal point outside
  expect_error(err(replaced(x, "opencv_storage>\n<image_width>", "storage>\n<image_width>")), "XML");
  expect_error(err(replaced(replaced(x, "<opencv_storage>", "<other>"), "</opencv_storage>", "</other>")),
               "opencv_storage");
  expect_error(err(replaced(x, " 0. 0. 1.</data>", " zero 0. 1.</data>")), "K.data[");
}

#ifdef BEELINE_HAVE_OPENCV
// Files written by cv::FileStorage itself, and the projection of cv::fisheye.
TEST_F(Calibration, OpenCvFileStorageWrittenByOpenCv) {
  const ToolCamera& c = ocv_cam;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(4, 1) << c.k1, c.k2, c.k3, c.k4);
  for (const char* name : {"cv.yml", "cv.yaml", "cv.xml"}) {
    const std::string p = path(name);
    {
      cv::FileStorage fs(p, cv::FileStorage::WRITE);
      ASSERT_TRUE(fs.isOpened());
      fs << "image_width" << 1280 << "image_height" << 960 << "K" << K << "D" << D;
    }
    const auto r = beeline::io::read_opencv_fisheye(p);
    ASSERT_TRUE(r.ok()) << name << ": " << r.error;
    expect_model(r.camera, c, 1280, 960);
    // The sample's names, a float matrix, cv::Size.
    {
      cv::FileStorage fs(p, cv::FileStorage::WRITE);
      cv::Mat Df;
      D.convertTo(Df, CV_32F);
      fs << "image_size" << cv::Size(1280, 960) << "camera_matrix" << K << "distortion_coefficients" << Df;
    }
    const auto r2 = beeline::io::read_opencv_fisheye(p);
    ASSERT_TRUE(r2.ok()) << name << ": " << r2.error;
    EXPECT_EQ(r2.camera.width, 1280);
    EXPECT_EQ(r2.camera.height, 960);
    EXPECT_FLOAT_EQ(static_cast<float>(r2.camera.model.k[1]), static_cast<float>(c.k1));  // written as float
  }
  // Our projection against cv::fisheye::projectPoints (forward rays only).
  const auto r = beeline::io::read_opencv_fisheye(path("cv.xml"));
  ASSERT_TRUE(r.ok()) << r.error;
  const auto r0 = beeline::io::read_opencv_fisheye(path("cv.yml"));  // float D: re-write the double file
  (void)r0;
  {
    cv::FileStorage fs(path("cv.xml"), cv::FileStorage::WRITE);
    fs << "K" << K << "D" << D;
  }
  const auto rd = beeline::io::read_opencv_fisheye(path("cv.xml"));
  ASSERT_TRUE(rd.ok()) << rd.error;
  std::vector<cv::Point3d> pts;
  for (const Vec3& p : test_rays()) {
    if (p.z() > 0.1) pts.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<cv::Point2d> img;
  cv::fisheye::projectPoints(pts, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
  ASSERT_EQ(img.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double u = 0, v = 0;
    ASSERT_TRUE(rd.camera.model.project(pts[i].x, pts[i].y, pts[i].z, u, v));
    EXPECT_NEAR(u, img[i].x, 1e-9);
    EXPECT_NEAR(v, img[i].y, 1e-9);
  }
}
#endif

// ---- the rig file ----------------------------------------------------------

void expect_same_camera(const CameraCalibration& a, const CameraCalibration& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.model.fu, b.model.fu);
  EXPECT_EQ(a.model.fv, b.model.fv);
  EXPECT_EQ(a.model.u0, b.model.u0);
  EXPECT_EQ(a.model.v0, b.model.v0);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.model.k[i], b.model.k[i]) << i;
}

void expect_same_rig(const Rig& a, const Rig& b) {
  expect_same_camera(a.cam0, b.cam0);
  expect_same_camera(a.cam1, b.cam1);
  EXPECT_EQ(a.R_cam1_cam0, b.R_cam1_cam0);
  EXPECT_EQ(a.t_cam1_cam0, b.t_cam1_cam0);
  EXPECT_EQ(a.R_body_cam0, b.R_body_cam0);
  EXPECT_EQ(a.remap.width, b.remap.width);
  EXPECT_EQ(a.remap.height, b.remap.height);
  EXPECT_EQ(a.remap.psi_min_deg, b.remap.psi_min_deg);
  EXPECT_EQ(a.remap.psi_max_deg, b.remap.psi_max_deg);
  EXPECT_EQ(a.remap.r_max, b.remap.r_max);
  EXPECT_EQ(a.match.num_disparities, b.match.num_disparities);
  EXPECT_EQ(a.match.window, b.match.window);
  EXPECT_EQ(a.match.window_cols, b.match.window_cols);
  EXPECT_EQ(a.cam0_extra_yaml, b.cam0_extra_yaml);
  EXPECT_EQ(a.cam1_extra_yaml, b.cam1_extra_yaml);
  EXPECT_EQ(a.extra_yaml, b.extra_yaml);
}

TEST(RigFile, ReferenceExampleHasRigMdValues) {
  const auto r = beeline::io::read_rig(BEELINE_EXAMPLE_RIG);
  ASSERT_TRUE(r.ok()) << r.error;
  const Rig& rig = r.rig;
  for (const CameraCalibration* c : {&rig.cam0, &rig.cam1}) {
    expect_model(*c, {300.0, 300.0, 639.5, 479.5, 0, 0, 0, 0}, 1280, 960);
  }
  EXPECT_EQ(rig.R_cam1_cam0, Mat3::Identity());
  EXPECT_EQ(rig.t_cam1_cam0, Vec3(0, 0, 0.2));
  EXPECT_EQ(rig.baseline(), 0.2);
  EXPECT_EQ(rig.R_body_cam0, beeline::mounting_upright());
  EXPECT_EQ(rig.remap.width, 200);
  EXPECT_EQ(rig.remap.height, 288);
  EXPECT_EQ(rig.remap.psi_min_deg, -100.0);
  EXPECT_EQ(rig.remap.psi_max_deg, 100.0);
  EXPECT_EQ(rig.remap.r_max, 3.5);
  EXPECT_EQ(rig.match.num_disparities, 16);
  EXPECT_EQ(rig.match.window, 9);
  EXPECT_TRUE(rig.cam0_extra_yaml.empty());
  EXPECT_TRUE(rig.extra_yaml.empty());
  // The defaults are the same values: a rig with no beeline section equals it.
  std::string text = slurp(BEELINE_EXAMPLE_RIG);
  text = text.substr(0, text.find("beeline:"));
  const auto bare = beeline::io::parse_rig(text);
  ASSERT_TRUE(bare.ok()) << bare.error;
  expect_same_rig(bare.rig, rig);
}

TEST(RigFile, KalibrCamchainIsARigWithDefaults) {
  const auto r = beeline::io::parse_rig(coaxial_camchain());
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.rig.remap.width, beeline::RemapParams{}.width);
  EXPECT_EQ(r.rig.match.window, beeline::MatchParams{}.window);
  EXPECT_EQ(r.rig.R_body_cam0, beeline::mounting_upright());
  EXPECT_NEAR(r.rig.baseline(), std::sqrt(0.2 * 0.2 + 0.0004 * 0.0004 + 0.0003 * 0.0003), 1e-15);
  EXPECT_NE(r.rig.cam0_extra_yaml.find("rostopic: /cam0/image_raw"), std::string::npos) << r.rig.cam0_extra_yaml;
  // Each beeline key alone: the others keep their defaults.
  const auto p = beeline::io::parse_rig(coaxial_camchain() + "beeline:\n  matcher:\n    window: 7\n  remap:\n    r_max: 3.0\n");
  ASSERT_TRUE(p.ok()) << p.error;
  EXPECT_EQ(p.rig.match.window, 7);
  EXPECT_EQ(p.rig.match.num_disparities, 16);
  EXPECT_EQ(p.rig.remap.r_max, 3.0);
  EXPECT_EQ(p.rig.remap.height, 288);
  EXPECT_EQ(p.rig.R_body_cam0, beeline::mounting_upright());
}

TEST_F(Calibration, RigRoundTripKeepsEverything) {
  const std::string text = coaxial_camchain() +
                           "beeline:\n  R_body_cam0:\n  - [0.0, 0.0, 1.0]\n  - [-1.0, 0.0, 0.0]\n  - [0.0, -1.0, 0.0]\n"
                           "  remap:\n    cols: 160\n    rows: 240\n    psi_min_deg: -90.5\n    psi_max_deg: 95.25\n"
                           "    r_max: 3.2\n  matcher:\n    disparities: 24\n    window: 21\n    window_cols: 5\n"
                           "notes:\n  who: bench rig\n  when: [2024, 5]\n";
  const auto a = beeline::io::read_rig(write("in.yaml", text));
  ASSERT_TRUE(a.ok()) << a.error;
  EXPECT_EQ(a.rig.R_body_cam0, beeline::mounting_upside_down());
  EXPECT_EQ(a.rig.remap.width, 160);
  EXPECT_EQ(a.rig.remap.psi_min_deg, -90.5);
  EXPECT_EQ(a.rig.match.num_disparities, 24);
  EXPECT_EQ(a.rig.match.window, 21);
  EXPECT_EQ(a.rig.match.window_cols, 5);
  EXPECT_LT((a.rig.R_cam1_cam0 - rig_R).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NE(a.rig.cam1_extra_yaml.find("cam_overlaps: [0]"), std::string::npos) << a.rig.cam1_extra_yaml;
  EXPECT_NE(a.rig.extra_yaml.find("who: bench rig"), std::string::npos) << a.rig.extra_yaml;
  const std::string out = path("out.yaml");
  const auto w = beeline::io::write_rig(out, a.rig);
  ASSERT_TRUE(w.ok()) << w.error;
  const auto b = beeline::io::read_rig(out);
  ASSERT_TRUE(b.ok()) << b.error << "\n" << slurp(out);
  expect_same_rig(a.rig, b.rig);
  // Writing again gives the same bytes; the output is still a Kalibr camchain.
  EXPECT_EQ(beeline::io::format_rig(b.rig), slurp(out));
  const auto k = beeline::io::read_kalibr_camchain(out);
  ASSERT_TRUE(k.ok()) << k.error;
  expect_projects_like(k.stereo.cam0, kalibr_cam0);
  EXPECT_NE(slurp(out).find("rostopic: /cam1/image_raw"), std::string::npos);
}

TEST_F(Calibration, RigFromEveryReader) {
  // Basalt's cameras (rearranged coaxially), and two OpenCV files plus a measured baseline.
  const auto basalt = beeline::io::read_basalt_calibration(write("calibration.json", basalt_json()));
  ASSERT_TRUE(basalt.ok()) << basalt.error;
  Rig rig = beeline::io::make_rig(basalt.stereo);
  expect_error(beeline::io::check_rig(rig), "cam1.T_cn_cnm1");  // side by side, not coaxial
  rig.R_cam1_cam0 = Mat3::Identity();
  rig.t_cam1_cam0 = Vec3(0, 0, 0.15);
  ASSERT_TRUE(beeline::io::write_rig(path("basalt_rig.yaml"), rig).ok());
  const auto back = beeline::io::read_rig(path("basalt_rig.yaml"));
  ASSERT_TRUE(back.ok()) << back.error;
  expect_projects_like(back.rig.cam1, basalt_cam1);

  const auto front = beeline::io::read_opencv_fisheye(write("front.yml", ocv_yaml()));
  const auto rear = beeline::io::read_opencv_fisheye(write("rear.xml", ocv_xml()));
  ASSERT_TRUE(front.ok() && rear.ok()) << front.error << rear.error;
  const Rig pair = beeline::io::make_rig(front.camera, rear.camera, 0.2);
  ASSERT_TRUE(beeline::io::write_rig(path("ocv_rig.yaml"), pair).ok());
  const auto pb = beeline::io::read_rig(path("ocv_rig.yaml"));
  ASSERT_TRUE(pb.ok()) << pb.error;
  expect_same_rig(pb.rig, pair);
  expect_projects_like(pb.rig.cam0, ocv_cam);
}

TEST_F(Calibration, RigWritesAGeneralModelInKalibrForm) {
  // d = 2 theta + ...: written as f' = 2 f, k' = k / 2, which projects the same.
  Rig rig = beeline::io::parse_rig(coaxial_camchain()).rig;
  const double k[5] = {2.0, -0.05, 0.004, -0.0003, 0.00002};
  rig.cam0.model = beeline::KannalaBrandt<double>(150.0, 149.5, 376.0, 240.0, k);
  ASSERT_TRUE(beeline::io::write_rig(path("g.yaml"), rig).ok());
  const auto r = beeline::io::read_rig(path("g.yaml"));
  ASSERT_TRUE(r.ok()) << r.error;
  for (const Vec3& p : test_rays()) {
    double u = 0, v = 0, ur = 0, vr = 0;
    ASSERT_TRUE(rig.cam0.model.project(p.x(), p.y(), p.z(), u, v));
    ASSERT_TRUE(r.rig.cam0.model.project(p.x(), p.y(), p.z(), ur, vr));
    EXPECT_NEAR(u, ur, 1e-9);
    EXPECT_NEAR(v, vr, 1e-9);
  }
}

TEST(RigFile, RemapCamerasFollowGenerateHpp) {
  Rig rig = beeline::io::parse_rig(coaxial_camchain()).rig;
  rig.R_body_cam0 = beeline::mounting_upside_down();
  const beeline::io::RigRemapCameras c = beeline::io::remap_cameras(rig);
  EXPECT_EQ(c.front.R_body_cam, rig.R_body_cam0);
  EXPECT_EQ(c.front.R_corr, Mat3::Identity());
  EXPECT_EQ(c.front.raw_width, 752);
  EXPECT_EQ(c.rear.raw_height, 480);
  EXPECT_EQ(c.rear.R_body_cam, rig.R_body_cam0);
  EXPECT_EQ(c.front.model.fu, kalibr_cam0.fx);
  EXPECT_EQ(c.rear.model.fu, kalibr_cam1.fx);
  // A body direction reaches the rear camera as Kalibr says: cam0 coordinates,
  // then T_cn_cnm1's rotation (translation does not act on directions).
  const Vec3 f(1.0, 0.3, -0.4);
  const Vec3 by_kalibr = rig.R_cam1_cam0 * (rig.R_body_cam0.transpose() * f);
  const Vec3 by_generator = (c.rear.R_body_cam * c.rear.R_corr).transpose() * f;
  EXPECT_LT((by_kalibr - by_generator).cwiseAbs().maxCoeff(), 1e-15);
  // And the tables can be generated from them.
  beeline::RemapParams p;
  p.width = 40;
  p.height = 30;
  std::vector<std::uint8_t> code(1200);
  std::vector<std::uint32_t> rows(31);
  std::vector<beeline::RemapTap> taps(1200 * 64);
  beeline::RemapTableBuffer buf{code.data(), code.size(), rows.data(), rows.size(), taps.data(), taps.size()};
  std::size_t n = 0;
  EXPECT_EQ(beeline::detail::build_remap_table(c.rear, p, &buf, n), beeline::Status::ok);
  EXPECT_GT(n, 0u);
}

TEST(RigFile, CheckFrameSizes) {
  const Rig rig = beeline::io::parse_rig(coaxial_camchain()).rig;
  EXPECT_EQ(beeline::io::check_frame_sizes(rig, 752, 480, 752, 480), "");
  EXPECT_EQ(beeline::io::check_frame_sizes(rig, 640, 480, 752, 480),
            "cam0.resolution: [752, 480] but the frames are 640 x 480");
  expect_error(beeline::io::check_frame_sizes(rig, 752, 480, 752, 479), "cam1.resolution");
}

TEST(RigFile, BaselineTolerance) {
  // cam1's centre at (dx, 0, -b) in cam0's frame, no rotation: t = (-dx, 0, b).
  const Rig base = beeline::io::parse_rig(coaxial_camchain()).rig;
  const auto check = [&base](double dx, double b) {
    Rig rig = base;
    rig.R_cam1_cam0 = Mat3::Identity();
    rig.t_cam1_cam0 = Vec3(-dx, 0, b);
    return beeline::io::check_rig(rig);
  };
  EXPECT_EQ(check(0.0019, 0.2), "");                  // within 2 mm
  expect_error(check(0.0021, 0.2), "cam1.T_cn_cnm1");  // beyond 2 mm (1 % of 0.2 m is 2 mm)
  EXPECT_EQ(check(0.0049, 0.5), "");                  // within 1 % of 0.5 m
  expect_error(check(0.0051, 0.5), "cam1.T_cn_cnm1");
  expect_error(check(0.0, 0.0), "zero baseline");
  expect_error(check(0.0, -0.2), "front");  // cam1 ahead of cam0
  expect_error(check(0.06, 0.0), "not along the optical axis");  // side by side
}

TEST(RigFile, Errors) {
  const std::string base = coaxial_camchain() + "beeline:\n  R_body_cam0:\n  - [0.0, 0.0, 1.0]\n  - [1.0, 0.0, 0.0]\n"
                                                "  - [0.0, 1.0, 0.0]\n  remap:\n    cols: 200\n    rows: 288\n"
                                                "    psi_min_deg: -100.0\n    psi_max_deg: 100.0\n    r_max: 3.5\n"
                                                "  matcher:\n    disparities: 16\n    window: 9\n";
  ASSERT_TRUE(beeline::io::parse_rig(base).ok()) << beeline::io::parse_rig(base).error;
  const auto err = [](const std::string& text) { return beeline::io::parse_rig(text).error; };
  // Missing camera keys.
  expect_error(err(replaced(base, "cam0:", "camX:")), "cam0");
  expect_error(err(replaced(base, "  intrinsics: [461", "  intrinsicz: [461")), "cam0.intrinsics");
  expect_error(err(replaced(base, "  resolution: [752, 480]\n  rostopic: /cam1", "  rostopic: /cam1")), "cam1.resolution");
  expect_error(err(replaced(base, "  T_cn_cnm1:\n", "  T_cn_cnmX:\n")), "cam1.T_cn_cnm1");
  // Models.
  EXPECT_EQ(err(replaced(base, "distortion_model: equidistant\n  intrinsics: [458", "distortion_model: radtan\n  intrinsics: [458")),
            "cam1.distortion_model: 'radtan' is not supported (need equidistant)");
  expect_error(err(replaced(base, "camera_model: pinhole", "camera_model: ds")), "cam0.camera_model");
  expect_error(err(replaced(base, "distortion_coeffs: [-0.0123", "distortion_coeffs: [.nan")), "cam0.distortion_coeffs[0]");
  // Rotations.
  expect_error(err(replaced(base, "  - [0.0, 0.0, 1.0]\n  - [1.0, 0.0, 0.0]", "  - [0.0, 0.0, 1.0]\n  - [1.1, 0.0, 0.0]")),
               "beeline.R_body_cam0");
  expect_error(err(replaced(base, "  - [0.0, 0.0, 1.0]\n  - [1.0, 0.0, 0.0]", "  - [0.0, 0.0, 1.0]\n  - [-1.0, 0.0, 0.0]")),
               "beeline.R_body_cam0");  // a reflection
  expect_error(err(replaced(base, "  - [0.0, 0.0, 1.0]\n  - [1.0, 0.0, 0.0]", "  - [0.0, 0.0, 1.0]\n  - [1.0, 0.0]")),
               "beeline.R_body_cam0");
  {
    const Mat3 bad = rig_R * 1.001;
    const std::string t = replaced(coaxial_camchain(), kalibr_matrix(rig_R, rig_t, "  "), kalibr_matrix(bad, rig_t, "  "));
    EXPECT_NE(err(t).find("cam1.T_cn_cnm1: the rotation part is not orthonormal"), std::string::npos) << err(t);
  }
  // Baselines.
  expect_error(err(replaced(coaxial_camchain(), kalibr_matrix(rig_R, rig_t, "  "), kalibr_matrix(rig_R, Vec3::Zero(), "  "))),
               "cam1.T_cn_cnm1: zero baseline");
  expect_error(err(replaced(coaxial_camchain(), kalibr_matrix(rig_R, rig_t, "  "),
                            kalibr_matrix(Mat3::Identity(), Vec3(-0.11, 0.0, 0.0), "  "))),
               "cam1.T_cn_cnm1");
  // The beeline section.
  expect_error(err(replaced(base, "    disparities: 16", "    dispartities: 16")), "beeline.matcher.dispartities");
  expect_error(err(replaced(base, "  matcher:", "  matchers:")), "beeline.matchers");
  expect_error(err(replaced(base, "    window: 9", "    window: 8")), "beeline.matcher.window");
  expect_error(err(replaced(base, "    window: 9", "    window: 9.0")), "beeline.matcher.window");
  expect_error(err(replaced(base, "    window: 9", "    window: 33")), "beeline.matcher.window: 33 must be odd, 3 to 31");
  EXPECT_EQ(err(replaced(base, "    window: 9", "    window: 31\n    window_cols: 7")), "");  // 217 pixels
  expect_error(err(replaced(base, "    window: 9", "    window: 31\n    window_cols: 9")),
               "beeline.matcher.window: 31 rows x 9 columns is over 225 pixels");
  expect_error(err(replaced(base, "    window: 9", "    window: 21")), "over 225 pixels");  // square: 21 x 21
  expect_error(err(replaced(base, "    window: 9", "    window: 9\n    window_cols: 4")), "beeline.matcher.window_cols");
  expect_error(err(replaced(base, "    window: 9", "    window: 9\n    window_cols: 17")), "beeline.matcher.window_cols");
  expect_error(err(replaced(base, "    window: 9", "    window: 9\n    window_cols: five")), "beeline.matcher.window_cols");
  expect_error(err(replaced(base, "    disparities: 16", "    disparities: 300")), "beeline.matcher.disparities");
  expect_error(err(replaced(base, "    cols: 200", "    cols: 200.5")), "beeline.remap.cols");
  expect_error(err(replaced(base, "    rows: 288", "    rows: 0")), "beeline.remap.rows");
  expect_error(err(replaced(base, "    psi_max_deg: 100.0", "    psi_max_deg: -120.0")), "beeline.remap.psi_max_deg");
  expect_error(err(replaced(base, "    r_max: 3.5", "    r_max: -1")), "beeline.remap.r_max");
  expect_error(err(replaced(base, "    r_max: 3.5", "    r_max: [3.5]")), "beeline.remap.r_max");
  expect_error(err(replaced(base, "  remap:\n    cols", "  remap: 5\n  remapx:\n    cols")), "beeline.remap");
  expect_error(err(base + "  extra: 1\n"), "beeline.extra");
  expect_error(err(base + "    window: [9\n"), "line");  // a syntax error: yaml-cpp's message, one line
  expect_error(beeline::io::read_rig("/nonexistent/rig.yaml").error, "/nonexistent/rig.yaml");
}

TEST_F(Calibration, RigWriteRefusesABadRigAndLeavesTheFile) {
  Rig rig = beeline::io::parse_rig(coaxial_camchain()).rig;
  const std::string p = write("rig.yaml", "keep me\n");
  rig.match.window = 4;
  const auto w = beeline::io::write_rig(p, rig);
  expect_error(w.error, "beeline.matcher.window");
  EXPECT_EQ(w.error.rfind(p, 0), 0u) << w.error;
  EXPECT_EQ(slurp(p), "keep me\n");
  rig.match.window = 9;
  rig.cam1.width = 0;
  rig.cam1.height = 0;
  expect_error(beeline::io::write_rig(p, rig).error, "cam1.resolution");
  EXPECT_EQ(slurp(p), "keep me\n");
  rig.cam1.width = 752;
  rig.cam1.height = 480;
  const auto missing = beeline::io::write_rig(path("no/such/dir/rig.yaml"), rig);
  EXPECT_FALSE(missing.ok());
  EXPECT_EQ(missing.error.find('\n'), std::string::npos);
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "rig.yaml");
}

// Found by fuzz_rig and fuzz_opencv_fisheye: values quoted in an error came
// with the file's line breaks and NUL bytes. Every error is one printable line.
bool printable_line(const std::string& e) {
  for (char c : e)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  return !e.empty();
}

TEST(CalibrationErrors, QuotedValuesWithControlCharactersStayOnOneLine) {
  static const char rig[] = "cam0:\x0a""  camera_model: pi\x00""nhole\x0a""  distortion_model: equidistant\x0a""  intrinsics: [460.629, 460.152, 362.68, 246.049]\x0a""  distoRtion_coeffs: [-0.0123, 0.0045, -0.02, 480]\x0a""cam1:\x0a""  T_cn_cnm1:\x0a""  - [10.0, 0.0, 1.0, 0.2]\x0a""  - [0.0' 0.0, 0.0, 1.0]\x0a""  camera_modcam0:\x0a""  caemer";
  const beeline::io::RigResult r = beeline::io::parse_rig(std::string(rig, sizeof rig - 1));
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(printable_line(r.error)) << r.error;
  const beeline::io::StereoResult k = beeline::io::parse_kalibr_camchain(std::string(rig, sizeof rig - 1));
  ASSERT_FALSE(k.ok());
  EXPECT_TRUE(printable_line(k.error)) << k.error;
  static const char ocv[] = "image_width: 640\x0a""image\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""\xff""_height: 480\x0a""camera_name: cam\x0a""came\x00""ra_matrix:\x0a""  rows: 3\x0a""  cols: 3\x0a""  data: [300.0, 0.0, 320\x0e""0, 0.0, 300.0, 240.0, 0.0, 0.0, 1.0]\x0a""distortion_model: equidistant\x0a""distortion_coefficients:\x0a""  rows: 1\x0a""  cols: 4\x0a""  data: [0.01, -0.002, 0.0003, 0.0]\x0a""";
  const beeline::io::CameraResult c = beeline::io::parse_opencv_fisheye(std::string(ocv, sizeof ocv - 1));
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(printable_line(c.error)) << c.error;
}

}  // namespace

#endif  // BEELINE_HAVE_CALIBRATION_IO
