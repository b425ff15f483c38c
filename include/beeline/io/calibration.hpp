// Calibration files in the formats users already have, and the rig file of
// rig.md (desktop only).
//
// Readers:
//   Kalibr camchain YAML      read_kalibr_camchain   cam0, cam1: pinhole + equidistant
//   Basalt calibration JSON   read_basalt_calibration value0: cameras 0 and 1, camera_type kb4
//   OpenCV fisheye file       read_opencv_fisheye    cv::FileStorage YAML or XML (also ROS camera_info YAML)
//   the rig file (rig.md)     read_rig / write_rig   a Kalibr camchain plus a `beeline` section
// Each camera becomes a KannalaBrandt<double> (k = {1, k1, k2, k3, k4}, the
// form Kalibr's "equidistant", Basalt's "kb4" and OpenCV's fisheye model share)
// plus its resolution. Pixel convention of all three tools and of beeline: the
// centre of the top-left pixel is (0, 0), so no offset is applied.
//
// Errors are values: every result has an `error` string, empty on success,
// otherwise one line naming the offending key as the file spells it, e.g.
//   "rig.yaml: cam1.distortion_model: 'radtan' is not supported (need equidistant)".
// read_* functions prefix the file's path; parse_* functions (text in memory)
// do not. Exceptions of the parsers are caught here and never leave.
//
// Dependencies (Debian): libyaml-cpp-dev (YAML), nlohmann-json3-dev (JSON,
// header-only), libtinyxml2-dev (XML). Link yaml-cpp and tinyxml2. OpenCV is
// not needed.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <tinyxml2.h>
#include <yaml-cpp/yaml.h>

#include "beeline/camera/kannala_brandt.hpp"
#include "beeline/io/atomic_file.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/stereo/sad.hpp"

namespace beeline::io {

using CalibMat3 = Eigen::Matrix<double, 3, 3>;
using CalibVec3 = Eigen::Matrix<double, 3, 1>;

// One camera. width = height = 0 means "not given" (an OpenCV file without
// image size); a rig needs them.
struct CameraCalibration {
  KannalaBrandt<double> model;
  int width = 0;
  int height = 0;
};

struct CameraResult {
  CameraCalibration camera;
  std::string error;
  bool ok() const noexcept { return error.empty(); }
};

// Two cameras and Kalibr's T_cn_cnm1 between them (metres):
//   p_cam1 = R_cam1_cam0 p_cam0 + t_cam1_cam0.
struct StereoCalibration {
  CameraCalibration cam0;
  CameraCalibration cam1;
  CalibMat3 R_cam1_cam0 = CalibMat3::Identity();
  CalibVec3 t_cam1_cam0 = CalibVec3::Zero();
  double baseline() const noexcept { return t_cam1_cam0.norm(); }
};

struct StereoResult {
  StereoCalibration stereo;
  std::string error;
  bool ok() const noexcept { return error.empty(); }
};

// The rig file (rig.md). cam0 is the front camera, cam1 the rear one.
// The rear camera's correction rotation is R_cam1_cam0 (T_cn_cnm1's rotation
// part; the identity for a perfect rig), the baseline the length of
// t_cam1_cam0. Only the fields rig.md names are stored: remap cols, rows,
// psi_min_deg, psi_max_deg, r_max and matcher disparities, window, plus
// beeline's optional matcher window_cols (written only when set); the other
// RemapParams / MatchParams fields keep their defaults on reading and are not
// written.
struct Rig {
  CameraCalibration cam0;
  CameraCalibration cam1;
  CalibMat3 R_cam1_cam0 = CalibMat3::Identity();
  CalibVec3 t_cam1_cam0{0.0, 0.0, 0.2};
  CalibMat3 R_body_cam0 = mounting_upright();  // cam0 -> body; default: rig.md's upright mounting
  RemapParams remap;                           // defaults: the chapter's Table 1
  MatchParams match;
  // Keys the rig file does not use (Kalibr's rostopic, cam_overlaps,
  // T_cam_imu, timeshift_cam_imu, other cameras ...), kept as YAML text (a
  // block mapping) and written back unchanged (values as text; comments and
  // quoting are not kept).
  std::string cam0_extra_yaml;
  std::string cam1_extra_yaml;
  std::string extra_yaml;  // top level

  double baseline() const noexcept { return t_cam1_cam0.norm(); }
};

struct RigResult {
  Rig rig;
  std::string error;
  bool ok() const noexcept { return error.empty(); }
};

struct WriteResult {
  std::string error;
  bool ok() const noexcept { return error.empty(); }
};

// The two cameras as the remap table generator takes them (generate.hpp):
// front: R_body_cam0, identity correction; rear: the same mounting with
// R_corr = R_cam1_cam0^T.
struct RigRemapCameras {
  RemapCamera front;
  RemapCamera rear;
};

// Tolerances of the rig checks.
// A rotation: max |R^T R - I| below rotation_tolerance and det R > 0 (the
// remap generator's test). The baseline: longer than min_baseline_m, and the
// rear camera's centre (-R^T t in cam0's frame) behind cam0 on its optical
// axis, its distance from the axis at most the larger of
// axis_tolerance_fraction of the baseline and axis_tolerance_m.
constexpr double rotation_tolerance = 1e-6;
constexpr double min_baseline_m = 1e-6;
constexpr double axis_tolerance_fraction = 0.01;
constexpr double axis_tolerance_m = 0.002;

// Which keys hold the camera matrix and the distortion in an OpenCV file.
// Empty: the first present of "K", "camera_matrix" and of "D",
// "distortion_coefficients". Give e.g. {"K1", "D1"} for a stereo file.
struct OpenCvKeys {
  std::string camera_matrix;
  std::string distortion;
};

namespace calib_detail {

// Control characters (line breaks, tabs, NUL ...), which a value quoted
// from the file may hold, become spaces: an error is one printable line.
inline std::string one_line(std::string s) {
  for (char& c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// Shortest text that reads back as the same double, always with a '.' (YAML
// 1.1 readers such as PyYAML, used by Kalibr, need it to see a float).
inline std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".na") != std::string::npos) return s;  // has a point, or nan / inf
  const std::size_t e = s.find('e');
  if (e == std::string::npos) return s + ".0";
  return s.substr(0, e) + ".0" + s.substr(e);
}

inline std::string format_number_for_message(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

inline bool read_text_file(const std::string& path, std::string& text, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = path + ": cannot open";
    return false;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) {
    error = path + ": read failed";
    return false;
  }
  text = ss.str();
  return true;
}

// OpenCV and Kalibr files start with "%YAML:1.0", which is not a valid YAML
// directive; it is blanked (a comment, so line numbers stay).
inline std::string strip_opencv_directive(std::string text) {
  std::size_t start = 0;
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF && static_cast<unsigned char>(text[1]) == 0xBB &&
      static_cast<unsigned char>(text[2]) == 0xBF)
    start = 3;
  if (text.compare(start, 6, "%YAML:") == 0) text[start] = '#';
  return text;
}

inline bool load_yaml(const std::string& text, YAML::Node& root, std::string& error) {
  try {
    root = YAML::Load(strip_opencv_directive(text));
  } catch (const YAML::Exception& e) {
    error = "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
            std::to_string(e.mark.column + 1) + ": " + one_line(e.msg);
    return false;
  }
  if (!root.IsMap()) {
    error = "the document is not a YAML mapping";
    return false;
  }
  return true;
}

// ---- YAML values -----------------------------------------------------------

inline bool yaml_number(const YAML::Node& n, double& v) {
  if (!n.IsScalar()) return false;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return std::isfinite(v);
}

inline bool yaml_int(const YAML::Node& n, int& v) {
  if (!n.IsScalar()) return false;
  try {
    v = n.as<int>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return true;
}

// A sequence of `count` finite numbers.
inline std::string yaml_numbers(const YAML::Node& n, const std::string& key, std::size_t count, const char* what,
                                double* out) {
  if (!n) return key + ": missing";
  if (!n.IsSequence() || n.size() != count)
    return key + ": need " + std::to_string(count) + " numbers " + what +
           (n.IsSequence() ? ", got " + std::to_string(n.size()) : std::string(", got no list"));
  for (std::size_t i = 0; i < count; ++i) {
    if (!yaml_number(n[i], out[i])) return key + "[" + std::to_string(i) + "]: not a finite number";
  }
  return {};
}

inline std::string yaml_string(const YAML::Node& n, const std::string& key, std::string& out) {
  if (!n) return key + ": missing";
  if (!n.IsScalar()) return key + ": need a string";
  out = n.Scalar();
  return {};
}

// A matrix written as a list of rows, each a list of numbers.
template <int R, int C>
inline std::string yaml_matrix(const YAML::Node& n, const std::string& key, Eigen::Matrix<double, R, C>& m) {
  const std::string shape = std::to_string(R) + "x" + std::to_string(C);
  if (!n) return key + ": missing";
  if (!n.IsSequence() || n.size() != static_cast<std::size_t>(R))
    return key + ": need a " + shape + " matrix (" + std::to_string(R) + " rows of " + std::to_string(C) + " numbers)";
  for (int i = 0; i < R; ++i) {
    const YAML::Node row = n[static_cast<std::size_t>(i)];
    if (!row.IsSequence() || row.size() != static_cast<std::size_t>(C))
      return key + ": need a " + shape + " matrix (row " + std::to_string(i) + " is not " + std::to_string(C) +
             " numbers)";
    for (int j = 0; j < C; ++j) {
      double v = 0;
      if (!yaml_number(row[static_cast<std::size_t>(j)], v))
        return key + "[" + std::to_string(i) + "][" + std::to_string(j) + "]: not a finite number";
      m(i, j) = v;
    }
  }
  return {};
}

// ---- semantic checks -------------------------------------------------------

inline std::string check_rotation(const CalibMat3& r, const std::string& key, const char* what) {
  if (!r.allFinite()) return key + ": " + what + " is not finite";
  const double orth = (r.transpose() * r - CalibMat3::Identity()).cwiseAbs().maxCoeff();
  const double det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) - r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                     r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
  if (!(orth < rotation_tolerance))
    return key + ": " + what + " is not orthonormal (max |R^T R - I| = " + format_number_for_message(orth) + ")";
  if (!(det > 0)) return key + ": " + what + " is a reflection (determinant " + format_number_for_message(det) + ")";
  return {};
}

// A 4x4 rigid transform [R t; 0 0 0 1].
inline std::string check_transform(const Eigen::Matrix<double, 4, 4>& t, const std::string& key) {
  if (t(3, 0) != 0 || t(3, 1) != 0 || t(3, 2) != 0 || t(3, 3) != 1) return key + ": the last row must be [0, 0, 0, 1]";
  return check_rotation(t.template topLeftCorner<3, 3>(), key, "the rotation part");
}

// The model and its resolution, in the words of one format.
struct CameraKeys {
  std::string focal;      // fu, fv
  std::string principal;  // u0, v0
  std::string distortion;
  std::string resolution;
};

inline std::string check_camera(const CameraCalibration& c, const CameraKeys& keys, bool need_resolution) {
  const KannalaBrandt<double>& m = c.model;
  if (!(std::isfinite(m.fu) && std::isfinite(m.fv) && m.fu > 0 && m.fv > 0))
    return keys.focal + ": the focal lengths must be positive (" + format_number_for_message(m.fu) + ", " +
           format_number_for_message(m.fv) + ")";
  if (!(std::isfinite(m.u0) && std::isfinite(m.v0))) return keys.principal + ": the principal point is not finite";
  for (double k : m.k) {
    if (!std::isfinite(k)) return keys.distortion + ": not finite";
  }
  if (!(m.k[0] > 0)) return keys.distortion + ": the linear term must be positive";
  if (!(m.theta_max() > 0))
    return keys.distortion + ": the model is not increasing near the axis (theta_d decreases from theta = 0)";
  if (c.width == 0 && c.height == 0) {
    if (need_resolution) return keys.resolution + ": missing";
    return {};
  }
  if (c.width <= 0 || c.height <= 0)
    return keys.resolution + ": the size must be positive (" + std::to_string(c.width) + " x " +
           std::to_string(c.height) + ")";
  if (c.width > 65536 || c.height > 65536)
    return keys.resolution + ": " + std::to_string(c.width) + " x " + std::to_string(c.height) +
           " is larger than 65536 pixels a side";
  if (m.u0 < 0 || m.u0 > c.width || m.v0 < 0 || m.v0 > c.height)
    return keys.principal + ": the principal point (" + format_number_for_message(m.u0) + ", " +
           format_number_for_message(m.v0) + ") lies outside the " + std::to_string(c.width) + " x " +
           std::to_string(c.height) + " image of " + keys.resolution;
  return {};
}

inline CameraKeys kalibr_keys(const std::string& cam) {
  return {cam + ".intrinsics", cam + ".intrinsics", cam + ".distortion_coeffs", cam + ".resolution"};
}

// T_b_a from two T_imu_x: T_b_a = T_imu_b^-1 T_imu_a (rotations R, translations t).
inline void relative_pose(const CalibMat3& R_imu_a, const CalibVec3& t_imu_a, const CalibMat3& R_imu_b,
                          const CalibVec3& t_imu_b, CalibMat3& R_b_a, CalibVec3& t_b_a) {
  R_b_a = R_imu_b.transpose() * R_imu_a;
  t_b_a = R_imu_b.transpose() * (t_imu_a - t_imu_b);
}

// ---- Kalibr ----------------------------------------------------------------

inline std::string parse_kalibr_camera(const YAML::Node& root, const std::string& cam, CameraCalibration& out) {
  const YAML::Node n = root[cam];
  if (!n) return cam + ": missing";
  if (!n.IsMap()) return cam + ": need a mapping";
  std::string s;
  if (std::string e = yaml_string(n["camera_model"], cam + ".camera_model", s); !e.empty()) return e;
  if (s != "pinhole") return cam + ".camera_model: '" + s + "' is not supported (need pinhole)";
  if (std::string e = yaml_string(n["distortion_model"], cam + ".distortion_model", s); !e.empty()) return e;
  if (s != "equidistant") return cam + ".distortion_model: '" + s + "' is not supported (need equidistant)";
  double in[4] = {0, 0, 0, 0};
  double dc[4] = {0, 0, 0, 0};
  if (std::string e = yaml_numbers(n["intrinsics"], cam + ".intrinsics", 4, "[fu, fv, pu, pv]", in); !e.empty())
    return e;
  if (std::string e = yaml_numbers(n["distortion_coeffs"], cam + ".distortion_coeffs", 4, "[k1, k2, k3, k4]", dc);
      !e.empty())
    return e;
  const YAML::Node res = n["resolution"];
  const std::string rkey = cam + ".resolution";
  if (!res) return rkey + ": missing";
  if (!res.IsSequence() || res.size() != 2) return rkey + ": need 2 integers [width, height]";
  int w = 0, h = 0;
  if (!yaml_int(res[0], w) || !yaml_int(res[1], h)) return rkey + ": need 2 integers [width, height]";
  out.model = KannalaBrandt<double>::from_opencv_fisheye(in[0], in[1], in[2], in[3], dc[0], dc[1], dc[2], dc[3]);
  out.width = w;
  out.height = h;
  return check_camera(out, kalibr_keys(cam), true);
}

inline std::string parse_transform(const YAML::Node& n, const std::string& key, CalibMat3& R, CalibVec3& t) {
  Eigen::Matrix<double, 4, 4> T;
  if (std::string e = yaml_matrix<4, 4>(n, key, T); !e.empty()) return e;
  if (std::string e = check_transform(T, key); !e.empty()) return e;
  R = T.topLeftCorner<3, 3>();
  t = T.topRightCorner<3, 1>();
  return {};
}

inline std::string parse_kalibr_root(const YAML::Node& root, StereoCalibration& out) {
  if (std::string e = parse_kalibr_camera(root, "cam0", out.cam0); !e.empty()) return e;
  if (std::string e = parse_kalibr_camera(root, "cam1", out.cam1); !e.empty()) return e;
  const YAML::Node cam1 = root["cam1"];
  if (cam1["T_cn_cnm1"]) return parse_transform(cam1["T_cn_cnm1"], "cam1.T_cn_cnm1", out.R_cam1_cam0, out.t_cam1_cam0);
  // A camera-IMU file without T_cn_cnm1: the relative pose from both T_cam_imu.
  const YAML::Node a = root["cam0"]["T_cam_imu"];
  const YAML::Node b = cam1["T_cam_imu"];
  if (!a || !b) return "cam1.T_cn_cnm1: missing (and no T_cam_imu in both cameras to derive it from)";
  CalibMat3 Ra, Rb;
  CalibVec3 ta, tb;
  if (std::string e = parse_transform(a, "cam0.T_cam_imu", Ra, ta); !e.empty()) return e;
  if (std::string e = parse_transform(b, "cam1.T_cam_imu", Rb, tb); !e.empty()) return e;
  // T_c1_c0 = T_c1_imu T_c0_imu^-1 = T_c1_imu T_imu_c0.
  out.R_cam1_cam0 = Rb * Ra.transpose();
  out.t_cam1_cam0 = tb - out.R_cam1_cam0 * ta;
  return {};
}

// ---- Basalt ----------------------------------------------------------------

using json = nlohmann::json;

inline std::string json_number(const json& obj, const std::string& parent, const char* name, double& v) {
  const std::string key = parent + "." + name;
  const auto it = obj.find(name);
  if (it == obj.end()) return key + ": missing";
  if (!it->is_number()) return key + ": not a number";
  v = it->get<double>();
  if (!std::isfinite(v)) return key + ": not a finite number";
  return {};
}

inline std::string parse_basalt_camera(const json& v0, std::size_t i, CameraCalibration& out, CalibMat3& R_imu_cam,
                                       CalibVec3& t_imu_cam) {
  const std::string idx = "[" + std::to_string(i) + "]";
  const json& intr = v0["intrinsics"][i];
  const std::string ikey = "value0.intrinsics" + idx;
  if (!intr.is_object()) return ikey + ": need an object";
  const auto type = intr.find("camera_type");
  if (type == intr.end()) return ikey + ".camera_type: missing";
  if (!type->is_string()) return ikey + ".camera_type: need a string";
  const std::string t = type->get<std::string>();
  if (t != "kb4") return ikey + ".camera_type: '" + t + "' is not supported (need kb4)";
  const auto p = intr.find("intrinsics");
  const std::string pkey = ikey + ".intrinsics";
  if (p == intr.end()) return pkey + ": missing";
  if (!p->is_object()) return pkey + ": need an object";
  const char* names[8] = {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"};
  double c[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int j = 0; j < 8; ++j) {
    if (std::string e = json_number(*p, pkey, names[j], c[j]); !e.empty()) return e;
  }
  const json& res = v0["resolution"][i];
  const std::string rkey = "value0.resolution" + idx;
  if (!res.is_array() || res.size() != 2 || !res[0].is_number_integer() || !res[1].is_number_integer())
    return rkey + ": need 2 integers [width, height]";
  const auto w = res[0].get<long long>();
  const auto h = res[1].get<long long>();
  if (w <= 0 || h <= 0 || w > 65536 || h > 65536)
    return rkey + ": " + std::to_string(w) + " x " + std::to_string(h) + " is not a valid image size";
  out.model = KannalaBrandt<double>::from_opencv_fisheye(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]);
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  const CameraKeys keys{pkey + ".fx", pkey + ".cx", pkey + ".k1", rkey};
  if (std::string e = check_camera(out, keys, true); !e.empty()) return e;

  const json& pose = v0["T_imu_cam"][i];
  const std::string tkey = "value0.T_imu_cam" + idx;
  if (!pose.is_object()) return tkey + ": need an object";
  const char* pnames[7] = {"px", "py", "pz", "qx", "qy", "qz", "qw"};
  double q[7] = {0, 0, 0, 0, 0, 0, 0};
  for (int j = 0; j < 7; ++j) {
    if (std::string e = json_number(pose, tkey, pnames[j], q[j]); !e.empty()) return e;
  }
  const double norm = std::sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]);
  if (!(std::fabs(norm - 1.0) < rotation_tolerance))
    return tkey + ": the quaternion (qx, qy, qz, qw) has norm " + format_number_for_message(norm) + ", not 1";
  const double x = q[3] / norm, y = q[4] / norm, z = q[5] / norm, w4 = q[6] / norm;
  R_imu_cam << 1 - 2 * (y * y + z * z), 2 * (x * y - z * w4), 2 * (x * z + y * w4),  //
      2 * (x * y + z * w4), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w4),           //
      2 * (x * z - y * w4), 2 * (y * z + x * w4), 1 - 2 * (x * x + y * y);
  t_imu_cam = CalibVec3(q[0], q[1], q[2]);
  return {};
}

inline std::string parse_basalt_json(const json& doc, StereoCalibration& out) {
  if (!doc.is_object()) return "the document is not a JSON object";
  const auto v0 = doc.find("value0");
  if (v0 == doc.end()) return "value0: missing";
  if (!v0->is_object()) return "value0: need an object";
  for (const char* name : {"intrinsics", "resolution", "T_imu_cam"}) {
    const auto it = v0->find(name);
    if (it == v0->end()) return std::string("value0.") + name + ": missing";
    if (!it->is_array()) return std::string("value0.") + name + ": need a list";
  }
  const std::size_t n = (*v0)["intrinsics"].size();
  if (n < 2) return "value0.intrinsics: need 2 cameras, got " + std::to_string(n);
  for (const char* name : {"resolution", "T_imu_cam"}) {
    if ((*v0)[name].size() != n)
      return std::string("value0.") + name + ": " + std::to_string((*v0)[name].size()) + " entries for " +
             std::to_string(n) + " cameras in value0.intrinsics";
  }
  CalibMat3 R0, R1;
  CalibVec3 t0, t1;
  if (std::string e = parse_basalt_camera(*v0, 0, out.cam0, R0, t0); !e.empty()) return e;
  if (std::string e = parse_basalt_camera(*v0, 1, out.cam1, R1, t1); !e.empty()) return e;
  relative_pose(R0, t0, R1, t1, out.R_cam1_cam0, out.t_cam1_cam0);
  return {};
}

// ---- OpenCV FileStorage ----------------------------------------------------

// The top-level entries of a FileStorage file that a camera needs, whatever
// the syntax: a matrix (rows, cols, data), a list of numbers (a scalar is a
// list of one) or a string.
struct OcvEntry {
  enum Kind { matrix, numbers, text, other } kind = other;
  int rows = 0;
  int cols = 0;
  std::vector<double> values;
  std::string str;
};

struct OcvDoc {
  std::vector<std::pair<std::string, OcvEntry>> entries;
  const OcvEntry* find(const std::string& key) const {
    for (const auto& e : entries) {
      if (e.first == key) return &e.second;
    }
    return nullptr;
  }
};

inline bool parse_number_text(const std::string& s, double& v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

inline std::vector<std::string> split_ws(const char* text) {
  std::vector<std::string> out;
  std::istringstream ss(text != nullptr ? text : "");
  std::string w;
  while (ss >> w) out.push_back(w);
  return out;
}

// A matrix entry's rows, cols and data; error names the key.
inline std::string ocv_matrix_values(const std::string& key, const std::string& rows, const std::string& cols,
                                     const std::vector<std::string>& data, OcvEntry& out) {
  double r = 0, c = 0;
  if (!parse_number_text(rows, r) || !parse_number_text(cols, c) || r < 0 || c < 0 || r != std::floor(r) ||
      c != std::floor(c) || r > 1e6 || c > 1e6)
    return key + ": rows and cols must be non-negative integers";
  out.kind = OcvEntry::matrix;
  out.rows = static_cast<int>(r);
  out.cols = static_cast<int>(c);
  out.values.clear();
  for (std::size_t i = 0; i < data.size(); ++i) {
    double v = 0;
    if (!parse_number_text(data[i], v)) return key + ".data[" + std::to_string(i) + "]: not a finite number";
    out.values.push_back(v);
  }
  if (out.values.size() != static_cast<std::size_t>(out.rows) * static_cast<std::size_t>(out.cols))
    return key + ": data has " + std::to_string(out.values.size()) + " numbers for rows x cols = " +
           std::to_string(out.rows) + " x " + std::to_string(out.cols);
  return {};
}

inline std::string ocv_from_yaml(const YAML::Node& root, OcvDoc& doc) {
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) continue;
    const std::string key = kv.first.Scalar();
    const YAML::Node& v = kv.second;
    OcvEntry e;
    if (v.IsMap() && v["rows"] && v["cols"] && v["data"]) {
      const YAML::Node data = v["data"];
      std::vector<std::string> items;
      if (data.IsSequence()) {
        for (const auto& x : data) items.push_back(x.IsScalar() ? x.Scalar() : std::string("?"));
      } else if (data.IsScalar()) {
        items.push_back(data.Scalar());
      } else {
        return key + ".data: need a list of numbers";
      }
      if (!v["rows"].IsScalar() || !v["cols"].IsScalar()) return key + ": rows and cols must be non-negative integers";
      if (std::string err = ocv_matrix_values(key, v["rows"].Scalar(), v["cols"].Scalar(), items, e); !err.empty())
        return err;
    } else if (v.IsSequence()) {
      e.kind = OcvEntry::numbers;
      for (const auto& x : v) {
        double d = 0;
        if (!x.IsScalar() || !parse_number_text(x.Scalar(), d)) {
          e.kind = OcvEntry::other;
          break;
        }
        e.values.push_back(d);
      }
    } else if (v.IsScalar()) {
      double d = 0;
      if (parse_number_text(v.Scalar(), d)) {
        e.kind = OcvEntry::numbers;
        e.values.push_back(d);
      } else {
        e.kind = OcvEntry::text;
        e.str = v.Scalar();
      }
    }
    doc.entries.emplace_back(key, std::move(e));
  }
  return {};
}

inline std::string ocv_from_xml(const std::string& text, OcvDoc& doc) {
  tinyxml2::XMLDocument xml;
  if (xml.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    return "XML syntax error: " + one_line(xml.ErrorStr() != nullptr ? xml.ErrorStr() : "unknown");
  const tinyxml2::XMLElement* root = xml.RootElement();
  if (root == nullptr || std::string(root->Name()) != "opencv_storage")
    return std::string("not an OpenCV FileStorage XML file (root element <") + (root ? root->Name() : "") +
           ">, need <opencv_storage>)";
  for (const tinyxml2::XMLElement* el = root->FirstChildElement(); el != nullptr; el = el->NextSiblingElement()) {
    const std::string key = el->Name();
    OcvEntry e;
    const tinyxml2::XMLElement* rows = el->FirstChildElement("rows");
    const tinyxml2::XMLElement* cols = el->FirstChildElement("cols");
    const tinyxml2::XMLElement* data = el->FirstChildElement("data");
    if (rows != nullptr && cols != nullptr && data != nullptr) {
      const char* rt = rows->GetText();
      const char* ct = cols->GetText();
      if (std::string err = ocv_matrix_values(key, rt ? rt : "", ct ? ct : "", split_ws(data->GetText()), e);
          !err.empty())
        return err;
    } else if (el->FirstChildElement() == nullptr) {
      const char* t = el->GetText();
      const std::vector<std::string> words = split_ws(t);
      e.kind = OcvEntry::numbers;
      for (const std::string& w : words) {
        double d = 0;
        if (!parse_number_text(w, d)) {
          e.kind = OcvEntry::text;
          break;
        }
        e.values.push_back(d);
      }
      if (e.kind == OcvEntry::text) {
        e.values.clear();
        e.str = t != nullptr ? t : "";
        // FileStorage quotes some strings: "..."
        if (e.str.size() >= 2 && e.str.front() == '"' && e.str.back() == '"') e.str = e.str.substr(1, e.str.size() - 2);
      }
    }
    doc.entries.emplace_back(key, std::move(e));
  }
  return {};
}

inline std::string ocv_pick(const OcvDoc& doc, const std::string& given, const char* a, const char* b,
                            std::string& key) {
  if (!given.empty()) {
    key = given;
    if (doc.find(key) == nullptr) return key + ": missing";
    return {};
  }
  for (const char* k : {a, b}) {
    if (doc.find(k) != nullptr) {
      key = k;
      return {};
    }
  }
  return std::string(a) + ": missing (also looked for " + b + ")";
}

inline std::string ocv_int(const OcvEntry& e, const std::string& key, int& v) {
  if (e.kind != OcvEntry::numbers || e.values.size() != 1 || e.values[0] != std::floor(e.values[0]) ||
      std::fabs(e.values[0]) > 1e9)
    return key + ": need an integer";
  v = static_cast<int>(e.values[0]);
  return {};
}

inline std::string ocv_camera(const OcvDoc& doc, const OpenCvKeys& keys, CameraCalibration& out) {
  if (const OcvEntry* m = doc.find("distortion_model")) {
    if (m->kind != OcvEntry::text || (m->str != "equidistant" && m->str != "fisheye"))
      return "distortion_model: '" + (m->kind == OcvEntry::text ? m->str : std::string("?")) +
             "' is not supported (need equidistant)";
  }
  if (const OcvEntry* f = doc.find("fisheye_model")) {
    int v = 0;
    if (std::string e = ocv_int(*f, "fisheye_model", v); !e.empty()) return e;
    if (v == 0) return "fisheye_model: 0, a pinhole (radial-tangential) calibration; need a fisheye one";
  }
  std::string kkey, dkey;
  if (std::string e = ocv_pick(doc, keys.camera_matrix, "K", "camera_matrix", kkey); !e.empty()) return e;
  if (std::string e = ocv_pick(doc, keys.distortion, "D", "distortion_coefficients", dkey); !e.empty()) return e;
  const OcvEntry& K = *doc.find(kkey);
  const OcvEntry& D = *doc.find(dkey);
  if (K.kind != OcvEntry::matrix) return kkey + ": need an OpenCV matrix (rows, cols, data)";
  if (K.rows != 3 || K.cols != 3)
    return kkey + ": need a 3x3 camera matrix, got " + std::to_string(K.rows) + "x" + std::to_string(K.cols);
  if (D.kind != OcvEntry::matrix) return dkey + ": need an OpenCV matrix (rows, cols, data)";
  if ((D.rows != 1 && D.cols != 1) || D.values.size() != 4)
    return dkey + ": " + std::to_string(D.rows) + "x" + std::to_string(D.cols) +
           " coefficients; the fisheye model has 4 (k1, k2, k3, k4)";
  const std::vector<double>& k = K.values;
  if (k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
    return kkey + ": not a camera matrix (need [fx, s, cx; 0, fy, cy; 0, 0, 1])";
  if (std::fabs(k[1]) > 1e-12 * std::fabs(k[0]))
    return kkey + ": skew " + format_number_for_message(k[1]) + " is not supported (need 0)";
  out.model = KannalaBrandt<double>::from_opencv_fisheye(k[0], k[4], k[2], k[5], D.values[0], D.values[1],
                                                         D.values[2], D.values[3]);
  out.width = 0;
  out.height = 0;
  const OcvEntry* w = doc.find("image_width");
  const OcvEntry* h = doc.find("image_height");
  std::string rkey = "image_width";
  if (w != nullptr || h != nullptr) {
    if (w == nullptr) return "image_width: missing (image_height is given)";
    if (h == nullptr) return "image_height: missing (image_width is given)";
    if (std::string e = ocv_int(*w, "image_width", out.width); !e.empty()) return e;
    if (std::string e = ocv_int(*h, "image_height", out.height); !e.empty()) return e;
    if (out.width <= 0 || out.height <= 0) return "image_width: the size must be positive";
  } else if (const OcvEntry* s = doc.find("image_size")) {
    rkey = "image_size";
    if (s->kind != OcvEntry::numbers || s->values.size() != 2 || s->values[0] != std::floor(s->values[0]) ||
        s->values[1] != std::floor(s->values[1]) || !(s->values[0] > 0) || !(s->values[1] > 0) ||
        s->values[0] > 65536 || s->values[1] > 65536)
      return "image_size: need 2 positive integers [width, height]";
    out.width = static_cast<int>(s->values[0]);
    out.height = static_cast<int>(s->values[1]);
  }
  return check_camera(out, {kkey, kkey, dkey, rkey}, false);
}

// ---- the rig file ----------------------------------------------------------

inline std::string extras_yaml(const YAML::Node& map, const std::vector<std::string>& known) {
  YAML::Node extra(YAML::NodeType::Map);
  bool any = false;
  for (const auto& kv : map) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    if (!key.empty() && std::find(known.begin(), known.end(), key) != known.end()) continue;
    extra[kv.first] = kv.second;
    any = true;
  }
  if (!any) return {};
  YAML::Emitter e;
  e << extra;
  std::string s = e.c_str();
  if (!s.empty() && s.back() != '\n') s += '\n';
  return s;
}

inline std::string unknown_key(const YAML::Node& map, const std::string& parent,
                               const std::vector<std::string>& known) {
  for (const auto& kv : map) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      return parent + "." + key + ": unknown key (known: " + list + ")";
    }
  }
  return {};
}

inline std::string parse_beeline(const YAML::Node& b, Rig& rig) {
  if (!b) return {};
  if (b.IsNull()) return {};
  if (!b.IsMap()) return "beeline: need a mapping";
  if (std::string e = unknown_key(b, "beeline", {"R_body_cam0", "remap", "matcher"}); !e.empty()) return e;
  if (b["R_body_cam0"]) {
    if (std::string e = yaml_matrix<3, 3>(b["R_body_cam0"], "beeline.R_body_cam0", rig.R_body_cam0); !e.empty())
      return e;
  }
  const auto get_int = [](const YAML::Node& parent, const char* name, const std::string& key, int& v) -> std::string {
    const YAML::Node n = parent[name];
    if (!n) return {};
    if (!yaml_int(n, v)) return key + ": need an integer";
    return {};
  };
  const auto get_double = [](const YAML::Node& parent, const char* name, const std::string& key,
                             double& v) -> std::string {
    const YAML::Node n = parent[name];
    if (!n) return {};
    if (!yaml_number(n, v)) return key + ": need a finite number";
    return {};
  };
  if (const YAML::Node r = b["remap"]) {
    if (!r.IsMap()) return "beeline.remap: need a mapping";
    if (std::string e = unknown_key(r, "beeline.remap", {"cols", "rows", "psi_min_deg", "psi_max_deg", "r_max"});
        !e.empty())
      return e;
    for (std::string e : {get_int(r, "cols", "beeline.remap.cols", rig.remap.width),
                          get_int(r, "rows", "beeline.remap.rows", rig.remap.height),
                          get_double(r, "psi_min_deg", "beeline.remap.psi_min_deg", rig.remap.psi_min_deg),
                          get_double(r, "psi_max_deg", "beeline.remap.psi_max_deg", rig.remap.psi_max_deg),
                          get_double(r, "r_max", "beeline.remap.r_max", rig.remap.r_max)}) {
      if (!e.empty()) return e;
    }
  }
  if (const YAML::Node m = b["matcher"]) {
    if (!m.IsMap()) return "beeline.matcher: need a mapping";
    if (std::string e = unknown_key(m, "beeline.matcher", {"disparities", "window", "window_cols"}); !e.empty())
      return e;
    for (std::string e : {get_int(m, "disparities", "beeline.matcher.disparities", rig.match.num_disparities),
                          get_int(m, "window", "beeline.matcher.window", rig.match.window),
                          get_int(m, "window_cols", "beeline.matcher.window_cols", rig.match.window_cols)}) {
      if (!e.empty()) return e;
    }
  }
  return {};
}

inline void write_row(std::string& out, const char* indent, const double* v, int n) {
  out += indent;
  out += "- [";
  for (int i = 0; i < n; ++i) {
    if (i > 0) out += ", ";
    out += format_double(v[i]);
  }
  out += "]\n";
}

// Block mapping text indented under a parent key.
inline void write_indented(std::string& out, const std::string& block, const char* indent) {
  std::size_t pos = 0;
  while (pos < block.size()) {
    std::size_t end = block.find('\n', pos);
    if (end == std::string::npos) end = block.size();
    if (end > pos) {
      out += indent;
      out.append(block, pos, end - pos);
    }
    out += '\n';
    pos = end + 1;
  }
}

inline void write_camera(std::string& out, const char* name, const CameraCalibration& c, const std::string& extra,
                         const CalibMat3* R, const CalibVec3* t) {
  const KannalaBrandt<double>& m = c.model;
  // d = k0 theta (1 + (k1/k0) theta^2 + ...): Kalibr's form with f = m k0.
  const double k0 = m.k[0];
  out += name;
  out += ":\n  camera_model: pinhole\n  distortion_model: equidistant\n";
  out += "  intrinsics: [" + format_double(m.fu * k0) + ", " + format_double(m.fv * k0) + ", " + format_double(m.u0) +
         ", " + format_double(m.v0) + "]\n";
  out += "  distortion_coeffs: [" + format_double(m.k[1] / k0) + ", " + format_double(m.k[2] / k0) + ", " +
         format_double(m.k[3] / k0) + ", " + format_double(m.k[4] / k0) + "]\n";
  out += "  resolution: [" + std::to_string(c.width) + ", " + std::to_string(c.height) + "]\n";
  if (R != nullptr && t != nullptr) {
    out += "  T_cn_cnm1:\n";
    for (int i = 0; i < 3; ++i) {
      const double row[4] = {(*R)(i, 0), (*R)(i, 1), (*R)(i, 2), (*t)(i)};
      write_row(out, "  ", row, 4);
    }
    const double last[4] = {0, 0, 0, 1};
    write_row(out, "  ", last, 4);
  }
  write_indented(out, extra, "  ");
}

template <typename Parse>
inline RigResult rig_guard(Parse&& parse) {
  RigResult r;
  try {
    r.error = one_line(parse(r.rig));
  } catch (const std::exception& e) {
    r.error = one_line(e.what());
  }
  return r;
}

}  // namespace calib_detail

// ---- public API ------------------------------------------------------------

// Kalibr camchain (camchain.yaml or camchain-imucam.yaml): cam0 and cam1 with
// camera_model pinhole, distortion_model equidistant, intrinsics [fu, fv, pu,
// pv], distortion_coeffs [k1, k2, k3, k4], resolution [w, h], and cam1's
// T_cn_cnm1. Without T_cn_cnm1, both cameras' T_cam_imu give it
// (T_c1_c0 = T_c1_imu T_c0_imu^-1). Other keys and cameras are ignored. The
// "%YAML:1.0" first line that Kalibr and OpenCV write is accepted.
inline StereoResult parse_kalibr_camchain(const std::string& text) {
  StereoResult r;
  try {
    YAML::Node root;
    if (!calib_detail::load_yaml(text, root, r.error)) return r;
    r.error = calib_detail::one_line(calib_detail::parse_kalibr_root(root, r.stereo));
  } catch (const std::exception& e) {
    r.error = calib_detail::one_line(e.what());
  }
  return r;
}

inline StereoResult read_kalibr_camchain(const std::string& path) {
  StereoResult r;
  std::string text;
  if (!calib_detail::read_text_file(path, text, r.error)) return r;
  r = parse_kalibr_camchain(text);
  if (!r.ok()) r.error = path + ": " + r.error;
  return r;
}

// Basalt calibration JSON (basalt_calibrate's calibration.json): value0 with
// intrinsics[i] {camera_type "kb4", intrinsics {fx, fy, cx, cy, k1..k4}},
// resolution[i] [w, h], T_imu_cam[i] {px, py, pz, qx, qy, qz, qw}. Cameras 0
// and 1 are read (a file with more keeps the rest unread); the relative pose
// is T_c1_c0 = T_imu_c1^-1 T_imu_c0. Quaternions must be unit to 1e-6.
inline StereoResult parse_basalt_calibration(const std::string& text) {
  StereoResult r;
  try {
    const calib_detail::json doc = calib_detail::json::parse(text);
    r.error = calib_detail::one_line(calib_detail::parse_basalt_json(doc, r.stereo));
  } catch (const calib_detail::json::parse_error& e) {
    r.error = "JSON syntax error: " + calib_detail::one_line(e.what());
  } catch (const std::exception& e) {
    r.error = calib_detail::one_line(e.what());
  }
  return r;
}

inline StereoResult read_basalt_calibration(const std::string& path) {
  StereoResult r;
  std::string text;
  if (!calib_detail::read_text_file(path, text, r.error)) return r;
  r = parse_basalt_calibration(text);
  if (!r.ok()) r.error = path + ": " + r.error;
  return r;
}

// One fisheye camera from a cv::FileStorage file, YAML or XML (told apart by
// the first character: '<' is XML), as written after cv::fisheye::calibrate:
//   camera matrix  "K", else "camera_matrix"            3x3, no skew
//   distortion     "D", else "distortion_coefficients"  4x1 or 1x4 (k1..k4)
//   image size     "image_width" + "image_height", else "image_size" [w, h];
//                  optional (width = height = 0 when absent)
// (keys overrides the first two). Rejected: other matrix shapes, 5 or more
// coefficients (cv::calibrateCamera's radial-tangential model), a
// "distortion_model" other than equidistant / fisheye, "fisheye_model: 0"
// (OpenCV's calibration sample). Matrices are read from any top-level mapping
// with rows, cols and data, so ROS camera_info YAML (distortion_model:
// equidistant) is read too.
inline CameraResult parse_opencv_fisheye(const std::string& text, const OpenCvKeys& keys = {}) {
  CameraResult r;
  try {
    calib_detail::OcvDoc doc;
    const std::size_t first = text.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
    if (first != std::string::npos && text[first] == '<') {
      r.error = calib_detail::ocv_from_xml(text, doc);
    } else {
      YAML::Node root;
      if (!calib_detail::load_yaml(text, root, r.error)) return r;
      r.error = calib_detail::ocv_from_yaml(root, doc);
    }
    if (r.ok()) r.error = calib_detail::ocv_camera(doc, keys, r.camera);
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  r.error = calib_detail::one_line(std::move(r.error));
  return r;
}

inline CameraResult read_opencv_fisheye(const std::string& path, const OpenCvKeys& keys = {}) {
  CameraResult r;
  std::string text;
  if (!calib_detail::read_text_file(path, text, r.error)) return r;
  r = parse_opencv_fisheye(text, keys);
  if (!r.ok()) r.error = path + ": " + r.error;
  return r;
}

// A rig from any reader's output, with the beeline section's defaults.
inline Rig make_rig(const StereoCalibration& s) {
  Rig rig;
  rig.cam0 = s.cam0;
  rig.cam1 = s.cam1;
  rig.R_cam1_cam0 = s.R_cam1_cam0;
  rig.t_cam1_cam0 = s.t_cam1_cam0;
  return rig;
}

// A nominal coaxial pair (e.g. two single-camera OpenCV files): cam1 the
// baseline (metres) behind cam0, no rotation between them.
inline Rig make_rig(const CameraCalibration& front, const CameraCalibration& rear, double baseline_m) {
  StereoCalibration s;
  s.cam0 = front;
  s.cam1 = rear;
  s.t_cam1_cam0 = CalibVec3(0, 0, baseline_m);
  return make_rig(s);
}

// Everything rig.md asks of a rig; empty if it holds, else one line naming
// the rig file's key. Both resolutions must be given.
inline std::string check_rig(const Rig& rig) {
  using calib_detail::format_number_for_message;
  if (std::string e = calib_detail::check_camera(rig.cam0, calib_detail::kalibr_keys("cam0"), true); !e.empty())
    return e;
  if (std::string e = calib_detail::check_camera(rig.cam1, calib_detail::kalibr_keys("cam1"), true); !e.empty())
    return e;
  if (std::string e = calib_detail::check_rotation(rig.R_cam1_cam0, "cam1.T_cn_cnm1", "the rotation part"); !e.empty())
    return e;
  const CalibVec3& t = rig.t_cam1_cam0;
  if (!t.allFinite()) return "cam1.T_cn_cnm1: the translation is not finite";
  const double b = t.norm();
  if (!(b > min_baseline_m)) return "cam1.T_cn_cnm1: zero baseline (the translation has length 0)";
  // The rear camera's centre in cam0's frame.
  const CalibVec3 c = -(rig.R_cam1_cam0.transpose() * t);
  const double off_axis = std::hypot(c.x(), c.y());
  const double tol = std::max(axis_tolerance_fraction * b, axis_tolerance_m);
  if (off_axis > tol)
    return "cam1.T_cn_cnm1: the baseline is not along the optical axis (cam1 sits " +
           format_number_for_message(off_axis) + " m off cam0's axis, tolerance " + format_number_for_message(tol) +
           " m; the rig must be coaxial)";
  if (!(c.z() < 0))
    return "cam1.T_cn_cnm1: cam1 is " + format_number_for_message(c.z()) +
           " m in front of cam0; cam0 must be the front camera (swap cam0 and cam1)";
  if (std::string e = calib_detail::check_rotation(rig.R_body_cam0, "beeline.R_body_cam0", "the rotation");
      !e.empty())
    return e;
  const RemapParams& p = rig.remap;
  if (p.width <= 0 || p.width > 65535)
    return "beeline.remap.cols: " + std::to_string(p.width) + " is not in 1..65535";
  if (p.height <= 0 || p.height > 65535)
    return "beeline.remap.rows: " + std::to_string(p.height) + " is not in 1..65535";
  if (!std::isfinite(p.psi_min_deg)) return "beeline.remap.psi_min_deg: not finite";
  if (!std::isfinite(p.psi_max_deg)) return "beeline.remap.psi_max_deg: not finite";
  if (!(p.psi_max_deg > p.psi_min_deg) || p.psi_max_deg - p.psi_min_deg > 360.0)
    return "beeline.remap.psi_max_deg: " + format_number_for_message(p.psi_max_deg) +
           " must be above beeline.remap.psi_min_deg (" + format_number_for_message(p.psi_min_deg) +
           ") by at most 360";
  if (!(std::isfinite(p.r_max) && p.r_max > 0))
    return "beeline.remap.r_max: " + format_number_for_message(p.r_max) + " must be positive";
  const MatchParams& m = rig.match;
  if (!sad_window_rows_valid(m.window))
    return "beeline.matcher.window: " + std::to_string(m.window) + " must be odd, 3 to " +
           std::to_string(sad_max_window_rows);
  if (!sad_window_cols_valid(m.window_cols))
    return "beeline.matcher.window_cols: " + std::to_string(m.window_cols) + " must be odd, 3 to " +
           std::to_string(sad_max_window) + " (or 0: square)";
  if (!sad_window_area_valid(m))
    return "beeline.matcher.window: " + std::to_string(m.rows()) + " rows x " + std::to_string(m.cols()) +
           " columns is over " + std::to_string(sad_max_window_area) + " pixels";
  if (m.num_disparities < 1 || m.num_disparities > 64)
    return "beeline.matcher.disparities: " + std::to_string(m.num_disparities) + " is not in 1..64";
  if (m.num_disparities >= p.height)
    return "beeline.matcher.disparities: " + std::to_string(m.num_disparities) +
           " must be below beeline.remap.rows (" + std::to_string(p.height) + ")";
  return {};
}

// The frames a rig is used with must have its resolutions: empty if they do,
// else one line naming cam0.resolution or cam1.resolution.
inline std::string check_frame_sizes(const Rig& rig, int cam0_width, int cam0_height, int cam1_width,
                                     int cam1_height) {
  const auto check = [](const CameraCalibration& c, const char* key, int w, int h) -> std::string {
    if (c.width == w && c.height == h) return {};
    return std::string(key) + ": [" + std::to_string(c.width) + ", " + std::to_string(c.height) + "] but the frames are " +
           std::to_string(w) + " x " + std::to_string(h);
  };
  if (std::string e = check(rig.cam0, "cam0.resolution", cam0_width, cam0_height); !e.empty()) return e;
  return check(rig.cam1, "cam1.resolution", cam1_width, cam1_height);
}

// The rig file of rig.md. A Kalibr camchain is a rig file: the beeline
// section and each of its keys are optional (defaults: rig.md), and the
// %YAML:1.0 line is accepted. Unknown keys inside `beeline` are errors (a
// misspelt key would silently take its default); other keys are kept in the
// *_extra_yaml fields. The result passes check_rig.
inline RigResult parse_rig(const std::string& text) {
  return calib_detail::rig_guard([&text](Rig& rig) -> std::string {
    YAML::Node loaded;
    std::string error;
    if (!calib_detail::load_yaml(text, loaded, error)) return error;
    const YAML::Node& root = loaded;  // const: looking up a missing key must not add it
    StereoCalibration s;
    if (std::string e = calib_detail::parse_kalibr_root(root, s); !e.empty()) return e;
    rig = make_rig(s);
    if (std::string e = calib_detail::parse_beeline(root["beeline"], rig); !e.empty()) return e;
    const std::vector<std::string> cam_keys = {"camera_model", "distortion_model", "intrinsics", "distortion_coeffs",
                                               "resolution"};
    std::vector<std::string> cam1_keys = cam_keys;
    cam1_keys.push_back("T_cn_cnm1");
    rig.cam0_extra_yaml = calib_detail::extras_yaml(root["cam0"], cam_keys);
    rig.cam1_extra_yaml = calib_detail::extras_yaml(root["cam1"], cam1_keys);
    rig.extra_yaml = calib_detail::extras_yaml(root, {"cam0", "cam1", "beeline"});
    return check_rig(rig);
  });
}

inline RigResult read_rig(const std::string& path) {
  RigResult r;
  std::string text;
  if (!calib_detail::read_text_file(path, text, r.error)) return r;
  r = parse_rig(text);
  if (!r.ok()) r.error = path + ": " + r.error;
  return r;
}

// The rig file's text, laid out as in rig.md (every beeline key written,
// numbers in the shortest form that reads back exactly). Does not check the
// rig; write_rig does.
inline std::string format_rig(const Rig& rig) {
  using calib_detail::format_double;
  std::string out;
  calib_detail::write_camera(out, "cam0", rig.cam0, rig.cam0_extra_yaml, nullptr, nullptr);
  calib_detail::write_camera(out, "cam1", rig.cam1, rig.cam1_extra_yaml, &rig.R_cam1_cam0, &rig.t_cam1_cam0);
  out += "beeline:\n  R_body_cam0:\n";
  for (int i = 0; i < 3; ++i) {
    const double row[3] = {rig.R_body_cam0(i, 0), rig.R_body_cam0(i, 1), rig.R_body_cam0(i, 2)};
    calib_detail::write_row(out, "  ", row, 3);
  }
  out += "  remap:\n";
  out += "    cols: " + std::to_string(rig.remap.width) + "\n";
  out += "    rows: " + std::to_string(rig.remap.height) + "\n";
  out += "    psi_min_deg: " + format_double(rig.remap.psi_min_deg) + "\n";
  out += "    psi_max_deg: " + format_double(rig.remap.psi_max_deg) + "\n";
  out += "    r_max: " + format_double(rig.remap.r_max) + "\n";
  out += "  matcher:\n";
  out += "    disparities: " + std::to_string(rig.match.num_disparities) + "\n";
  out += "    window: " + std::to_string(rig.match.window) + "\n";
  if (rig.match.window_cols != 0) out += "    window_cols: " + std::to_string(rig.match.window_cols) + "\n";
  calib_detail::write_indented(out, rig.extra_yaml, "");
  return out;
}

// Checks the rig (check_rig) and writes it atomically: on any error the file
// is left as it was.
inline WriteResult write_rig(const std::string& path, const Rig& rig) {
  WriteResult r;
  try {
    if (std::string e = check_rig(rig); !e.empty()) {
      r.error = path + ": " + e;
      return r;
    }
    const std::string text = format_rig(rig);
    std::string error;
    if (!write_file_atomic(path, text.data(), text.size(), &error)) r.error = error;
  } catch (const std::exception& e) {
    r.error = path + ": " + calib_detail::one_line(e.what());
  }
  return r;
}

// The two cameras for generate_remap_table (generate.hpp).
inline RigRemapCameras remap_cameras(const Rig& rig) {
  RigRemapCameras c;
  c.front.model = rig.cam0.model;
  c.front.raw_width = rig.cam0.width;
  c.front.raw_height = rig.cam0.height;
  c.front.R_body_cam = rig.R_body_cam0;
  c.front.R_corr = CalibMat3::Identity();
  c.rear.model = rig.cam1.model;
  c.rear.raw_width = rig.cam1.width;
  c.rear.raw_height = rig.cam1.height;
  c.rear.R_body_cam = rig.R_body_cam0;
  c.rear.R_corr = rig.R_cam1_cam0.transpose();
  return c;
}

}  // namespace beeline::io
