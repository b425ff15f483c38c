// Stereo alignment (chapter 3.2; desktop only: heap, double, NLopt): the
// 3-DOF correction rotation of the rear camera that minimises the mean
// absolute difference between the two remapped views of a distant scene.
//
// For a distant scene the disparity K / rho is ~0, so with a correct rig the
// front and rear remapped images coincide. The rear camera's correction is
// R_corr = R_init * Exp(w) (RemapCamera's convention: a rotation in the
// camera's own frame; R_init is the rig's current correction), with w a
// rotation vector bounded to +-bound_deg per component, found by NLopt's
// LN_BOBYQA (Powell's bound-constrained quadratic-model method, as in the
// chapter).
//
// The objective does not build a remap table per evaluation: for every pixel
// of the alignment grid (the geometry.md layout of `layout`), the body ray f
// goes through each camera's Kannala-Brandt model and the raw image is
// sampled bilinearly (float). The front view is computed once per level, the
// rear view per evaluation; the cost is the mean |front - rear| over the
// pixels both cameras see (grey levels, 0..255). Coarse to fine: level l
// uses the raw frames box-downsampled 2^l times (the camera model scaled to
// match) and a grid of layout.width / 2^l x layout.height / 2^l, each level
// starting from the previous one's result.
//
// Dependency: NLopt's C++ interface (Debian libnlopt-cxx-dev; CMake:
// find_package(NLopt CONFIG), link ${NLOPT_LIBRARIES}).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlopt.hpp>

#include "beeline/camera/kannala_brandt.hpp"
#include "beeline/core/image.hpp"
#include "beeline/remap/generate.hpp"

namespace beeline::io {

using AlignMat3 = Eigen::Matrix<double, 3, 3>;
using AlignVec3 = Eigen::Matrix<double, 3, 1>;

// Rodrigues: the rotation by |w| (rad) about w / |w|.
inline AlignMat3 rotation_exp(const AlignVec3& w) noexcept {
  const double a = w.norm();
  AlignMat3 k;
  k << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  if (a < 1e-12) return AlignMat3::Identity() + k;
  return AlignMat3::Identity() + (std::sin(a) / a) * k + ((1.0 - std::cos(a)) / (a * a)) * (k * k);
}

// The rotation vector of R (|w| in [0, pi]); the inverse of rotation_exp.
inline AlignVec3 rotation_log(const AlignMat3& r) noexcept {
  const double c = std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);
  const double a = std::acos(c);
  const AlignVec3 v(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  if (a < 1e-9) return 0.5 * v;
  if (a > 3.14159265358979323846 - 1e-6) {
    // Near pi: the axis from the diagonal.
    AlignVec3 axis(std::sqrt(std::max(0.0, 0.5 * (r(0, 0) + 1.0))), std::sqrt(std::max(0.0, 0.5 * (r(1, 1) + 1.0))),
                   std::sqrt(std::max(0.0, 0.5 * (r(2, 2) + 1.0))));
    if (r(0, 1) < 0) axis.y() = -axis.y();
    if (r(0, 2) < 0) axis.z() = -axis.z();
    return a * axis.normalized();
  }
  return (a / (2.0 * std::sin(a))) * v;
}

// The angle (rad) of the rotation between a and b: |log(a^T b)|.
inline double rotation_angle_between(const AlignMat3& a, const AlignMat3& b) noexcept {
  return rotation_log(a.transpose() * b).norm();
}

struct StereoAlignParams {
  // The alignment grid: psi range and r_max of the remapped view, and the
  // finest level's size (a grid denser than the matching layout, about one
  // sample per raw pixel, registers better; e.g. twice rig.remap's size).
  RemapParams layout;
  int levels = 3;                // coarse to fine: 2^(levels-1) ... 1
  double bound_deg = 5.0;        // |w_i| <= bound, about R_init
  double initial_step_deg = 1.0;  // BOBYQA's initial trust radius at the coarsest level, halved per level
  double xtol_deg = 1e-4;        // stop when a step changes every w_i by less
  int max_evaluations = 300;     // per level
};

// One objective evaluation, for a progress display.
struct StereoAlignProgress {
  int level = 0;              // 2^level downsampling (counts down to 0)
  int evaluation = 0;         // 1-based, within the level
  int total_evaluations = 0;  // over all levels
  double cost = 0.0;          // mean |front - rear| of this evaluation, grey levels
  double best_cost = 0.0;     // the level's best so far
  AlignVec3 w_deg = AlignVec3::Zero();  // this evaluation's rotation vector about R_init, degrees
  std::size_t pixels = 0;     // pixels both cameras see
};

using StereoAlignCallback = std::function<void(const StereoAlignProgress&)>;

struct StereoAlignResult {
  std::string error;  // empty on success, else one line
  AlignMat3 R_corr = AlignMat3::Identity();  // the rear camera's refined correction (RemapCamera::R_corr)
  AlignVec3 w_deg = AlignVec3::Zero();       // R_corr = R_init Exp(w), degrees
  double cost_before = 0.0;  // finest level, at R_init
  double cost_after = 0.0;   // finest level, at R_corr
  std::size_t pixels = 0;    // finest level pixels in cost_after
  int evaluations = 0;
  bool at_bound = false;     // a component ended within 1 % of the bound: widen it or check the rig
  bool ok() const noexcept { return error.empty(); }
};

namespace align_detail {

constexpr double deg = 3.14159265358979323846 / 180.0;

// A float image, and the camera model that goes with its pixel grid.
struct Level {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;
  KannalaBrandt<double> model;
};

// 2 x 2 box downsampling: new pixel (u', v') averages old 2u'..2u'+1, so its
// centre is old 2u' + 1/2 and u' = (u - 1/2) / 2.
inline Level downsample(const Level& in) {
  Level out;
  out.width = in.width / 2;
  out.height = in.height / 2;
  out.pixels.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height));
  const auto at = [&in](int x, int y) {
    return in.pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(in.width) + static_cast<std::size_t>(x)];
  };
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      out.pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) + static_cast<std::size_t>(x)] =
          0.25f * (at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1));
  out.model = in.model;
  out.model.fu *= 0.5;
  out.model.fv *= 0.5;
  out.model.u0 = 0.5 * (in.model.u0 - 0.5);
  out.model.v0 = 0.5 * (in.model.v0 - 0.5);
  out.model.update_range();
  return out;
}

// Bilinear sample; false outside [0, w-1] x [0, h-1].
inline bool sample(const Level& img, double u, double v, float& out) noexcept {
  if (!(u >= 0.0) || !(v >= 0.0) || u > img.width - 1 || v > img.height - 1) return false;
  int x = static_cast<int>(u), y = static_cast<int>(v);
  if (x > img.width - 2) x = img.width - 2;
  if (y > img.height - 2) y = img.height - 2;
  const float fx = static_cast<float>(u - x), fy = static_cast<float>(v - y);
  const float* p = img.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) +
                   static_cast<std::size_t>(x);
  const float* q = p + img.width;
  const float top = p[0] + fx * (p[1] - p[0]);
  const float bottom = q[0] + fx * (q[1] - q[0]);
  out = top + fy * (bottom - top);
  return true;
}

// One level's fixed data: the grid's body rays and the front view.
struct Grid {
  std::vector<AlignVec3> rays;  // body rays of the pixels the front camera sees
  std::vector<float> front;     // front view at those pixels
};

inline Grid make_grid(const RemapParams& p, const Level& front, const AlignMat3& front_cam_from_body) {
  Grid g;
  const double psi0 = p.psi_min_deg * deg;
  const double dpsi = (p.psi_max_deg - p.psi_min_deg) * deg / p.width;
  const double dr = p.r_max / p.height;
  g.rays.reserve(static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height));
  for (int k = 0; k < p.height; ++k) {
    for (int c = 0; c < p.width; ++c) {
      const double psi = psi0 + (c + 0.5) * dpsi;
      const AlignVec3 f(dr * (k + 0.5), std::sin(psi), std::cos(psi));
      const AlignVec3 ray = front_cam_from_body * f;
      double u = 0, v = 0;
      float s = 0;
      if (!front.model.project(ray.x(), ray.y(), ray.z(), u, v) || !sample(front, u, v, s)) continue;
      g.rays.push_back(f);
      g.front.push_back(s);
    }
  }
  return g;
}

// Mean |front - rear| over the grid pixels the rear camera (cam_from_body)
// sees; +inf if it sees none.
inline double cost(const Grid& g, const Level& rear, const AlignMat3& cam_from_body, std::size_t& pixels) noexcept {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < g.rays.size(); ++i) {
    const AlignVec3 ray = cam_from_body * g.rays[i];
    double u = 0, v = 0;
    float s = 0;
    if (!rear.model.project(ray.x(), ray.y(), ray.z(), u, v) || !sample(rear, u, v, s)) continue;
    sum += std::fabs(static_cast<double>(s) - static_cast<double>(g.front[i]));
    ++n;
  }
  pixels = n;
  return n == 0 ? std::numeric_limits<double>::infinity() : sum / static_cast<double>(n);
}

struct Objective {
  const Grid* grid = nullptr;
  const Level* rear = nullptr;
  AlignMat3 body_cam;  // R_body_cam R_init: the rear camera's orientation before the correction
  const StereoAlignCallback* callback = nullptr;
  int level = 0;
  int evaluations = 0;
  int* total = nullptr;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x = std::vector<double>(3, 0.0);
  std::size_t best_pixels = 0;

  double eval(const std::vector<double>& x) {
    const AlignVec3 w(x[0], x[1], x[2]);
    const AlignMat3 cam_from_body = (body_cam * rotation_exp(w)).transpose();
    std::size_t n = 0;
    const double c = cost(*grid, *rear, cam_from_body, n);
    ++evaluations;
    ++*total;
    if (c < best) {
      best = c;
      best_x = x;
      best_pixels = n;
    }
    if (callback != nullptr && *callback) {
      StereoAlignProgress pr;
      pr.level = level;
      pr.evaluation = evaluations;
      pr.total_evaluations = *total;
      pr.cost = c;
      pr.best_cost = best;
      pr.w_deg = w / deg;
      pr.pixels = n;
      (*callback)(pr);
    }
    // BOBYQA needs finite values: a view with no overlap is the worst case.
    return std::isfinite(c) ? c : 1e6;
  }

  static double thunk(const std::vector<double>& x, std::vector<double>& grad, void* data) {
    (void)grad;  // derivative-free
    return static_cast<Objective*>(data)->eval(x);
  }
};

inline Level to_level(ImageView<const std::uint8_t> img, const KannalaBrandt<double>& model) {
  Level l;
  l.width = img.width;
  l.height = img.height;
  l.pixels.resize(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  for (int y = 0; y < img.height; ++y) {
    const std::uint8_t* row = img.row(y);
    for (int x = 0; x < img.width; ++x)
      l.pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x)] = row[x];
  }
  l.model = model;
  return l;
}

}  // namespace align_detail

// Finds the rear camera's correction rotation from raw frames of a distant
// scene. front / rear: the cameras as remap_cameras(rig) gives them (their
// raw sizes must be the frames'); rear.R_corr is the starting point R_init.
// The front camera's correction is used as it is. `progress` is called after
// every objective evaluation. Errors (one line): frame sizes, bad
// parameters, a layout the cameras do not see, NLopt failures.
inline StereoAlignResult align_stereo(ImageView<const std::uint8_t> front_raw, ImageView<const std::uint8_t> rear_raw,
                                      const RemapCamera& front, const RemapCamera& rear,
                                      const StereoAlignParams& params = {}, const StereoAlignCallback& progress = {}) {
  using namespace align_detail;
  StereoAlignResult res;
  res.R_corr = rear.R_corr;
  if (check_view(front_raw) != Status::ok || check_view(rear_raw) != Status::ok || front_raw.width < 2 ||
      front_raw.height < 2 || rear_raw.width < 2 || rear_raw.height < 2) {
    res.error = "stereo alignment: empty frame or bad view";
    return res;
  }
  if (!front_raw.same_size(front.raw_width, front.raw_height) || !rear_raw.same_size(rear.raw_width, rear.raw_height)) {
    res.error = "stereo alignment: the frames are not the cameras' raw sizes";
    return res;
  }
  if (params.levels < 1 || params.levels > 6 || !(params.bound_deg > 0.0 && params.bound_deg <= 45.0) ||
      !(params.initial_step_deg > 0.0) || !(params.xtol_deg > 0.0) || params.max_evaluations < 10) {
    res.error = "stereo alignment: bad parameters (levels 1..6, bound 0..45 deg, positive step and tolerance, "
                "at least 10 evaluations)";
    return res;
  }
  RemapParams lp = params.layout;
  if (::beeline::detail::check_remap_inputs(front, lp) != Status::ok ||
      ::beeline::detail::check_remap_inputs(rear, lp) != Status::ok) {
    res.error = "stereo alignment: bad layout or camera";
    return res;
  }
  try {
    // The pyramids, finest first.
    std::vector<Level> fp, rp;
    fp.push_back(to_level(front_raw, front.model));
    rp.push_back(to_level(rear_raw, rear.model));
    for (int l = 1; l < params.levels; ++l) {
      if (fp.back().width < 16 || fp.back().height < 16 || rp.back().width < 16 || rp.back().height < 16) break;
      fp.push_back(downsample(fp.back()));
      rp.push_back(downsample(rp.back()));
    }
    const AlignMat3 front_cam_from_body = (front.R_body_cam * front.R_corr).transpose();
    const AlignMat3 body_cam = rear.R_body_cam * rear.R_corr;
    const double bound = params.bound_deg * deg;
    std::vector<double> x(3, 0.0);
    int total = 0;
    const int top = static_cast<int>(fp.size()) - 1;
    for (int l = top; l >= 0; --l) {
      RemapParams gp = lp;
      gp.width = std::max(8, lp.width >> l);
      gp.height = std::max(8, lp.height >> l);
      const Grid grid = make_grid(gp, fp[static_cast<std::size_t>(l)], front_cam_from_body);
      if (grid.rays.size() < 64) {
        res.error = "stereo alignment: the front camera sees fewer than 64 pixels of the layout";
        return res;
      }
      Objective obj;
      obj.grid = &grid;
      obj.rear = &rp[static_cast<std::size_t>(l)];
      obj.body_cam = body_cam;
      obj.callback = &progress;
      obj.level = l;
      obj.total = &total;
      if (l == 0) {
        std::size_t n = 0;
        res.cost_before = cost(grid, rp[0], body_cam.transpose(), n);
      }
      nlopt::opt opt(nlopt::LN_BOBYQA, 3);
      opt.set_lower_bounds(std::vector<double>(3, -bound));
      opt.set_upper_bounds(std::vector<double>(3, bound));
      opt.set_min_objective(&Objective::thunk, &obj);
      opt.set_xtol_abs(params.xtol_deg * deg);
      opt.set_maxeval(params.max_evaluations);
      const double step = std::min(params.initial_step_deg * deg / static_cast<double>(1 << (top - l)), 0.5 * bound);
      opt.set_initial_step(step);
      double minf = 0.0;
      std::vector<double> xl = x;
      // BOBYQA needs the start strictly inside the bounds.
      for (double& v : xl) v = std::clamp(v, -bound, bound);
      try {
        opt.optimize(xl, minf);
      } catch (const nlopt::roundoff_limited&) {
        // The best point so far is kept below.
      }
      x = obj.best_x;
      if (l == 0) {
        res.cost_after = obj.best;
        res.pixels = obj.best_pixels;
      }
    }
    res.evaluations = total;
    const AlignVec3 w(x[0], x[1], x[2]);
    res.w_deg = w / deg;
    res.R_corr = rear.R_corr * rotation_exp(w);
    for (double v : x) res.at_bound = res.at_bound || std::fabs(v) > 0.99 * bound;
  } catch (const std::exception& e) {
    res.error = std::string("stereo alignment: ") + e.what();
  }
  return res;
}

}  // namespace beeline::io
