// Accuracy of the SAD matcher on the real stereo pairs in BEELINE_DATA_DIR
// (stereo/README.md there: datasets, conventions, scoring protocols).
// Desktop code, shared by tests/data/middlebury_test.cpp and
// bench/stereo_eval/stereo_eval.cpp. The data are read at run time and never
// copied into the repository.
//
// Our pipeline is exactly `beeline match --axis x`: grey by stb's luma,
// Scharr along x (scharr_u8, shift 2), transpose and mirror
// (io/matching_frame.hpp), SadMatcher, back to the left frame.
#pragma once

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <stb_image.h>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/io/image_io.hpp"
#include "beeline/io/matching_frame.hpp"
#include "beeline/stereo/sad.hpp"

namespace beeline_eval {

// ------------------------------------------------------------ datasets

struct SetInfo {
  const char* name;
  const char* left;
  const char* right;
  const char* gt;    // left-view ground truth, stored = d * scale, 0 = unknown
  int scale;
  int disparities;   // README's search range 0..N-1
  bool masks;        // derived/{nonocc,all,disc}.pgm exist
};

inline const std::vector<SetInfo>& middlebury_sets() {
  static const std::vector<SetInfo> sets = {
      {"tsukuba", "scene1.row3.col3.ppm", "scene1.row3.col4.ppm", "truedisp.row3.col3.pgm", 16, 16, true},
      {"venus", "im2.ppm", "im6.ppm", "disp2.pgm", 8, 20, true},
      {"sawtooth", "im2.ppm", "im6.ppm", "disp2.pgm", 8, 20, false},
      {"map", "im0.pgm", "im1.pgm", "disp0.pgm", 8, 30, false},
      {"teddy", "im2.ppm", "im6.ppm", "disp2.pgm", 4, 60, true},
      {"cones", "im2.ppm", "im6.ppm", "disp2.pgm", 4, 60, true},
  };
  return sets;
}

inline const SetInfo* find_set(const std::string& name) {
  for (const SetInfo& s : middlebury_sets())
    if (name == s.name) return &s;
  return nullptr;
}

// Scoring regions. For sets without masks (sawtooth, map) every region is
// "GT > 0", which includes their occlusions (README).
enum Region : int { nonocc = 0, all = 1, disc = 2, region_count = 3 };
inline const char* region_name(int r) { return r == nonocc ? "nonocc" : (r == all ? "all" : "disc"); }

struct Dataset {
  std::string name;
  int width = 0;
  int height = 0;
  int disparities = 0;
  bool masks = false;
  beeline::io::GreyImage left, right;
  std::vector<float> gt;                       // px, NaN = unknown
  std::vector<std::uint8_t> region[region_count];  // 1 = scored
  std::string error;                           // empty on success
  bool ok() const noexcept { return error.empty(); }
};

inline std::size_t pixel_count(int w, int h) { return static_cast<std::size_t>(w) * static_cast<std::size_t>(h); }

inline Dataset load_middlebury(const std::string& data_dir, const SetInfo& info) {
  Dataset ds;
  ds.name = info.name;
  ds.disparities = info.disparities;
  ds.masks = info.masks;
  const std::string dir = data_dir + "/stereo/" + info.name + "/";
  ds.left = beeline::io::load_grey(dir + info.left);
  ds.right = beeline::io::load_grey(dir + info.right);
  beeline::io::GreyImage gt = beeline::io::load_grey(dir + info.gt);
  for (const beeline::io::GreyImage* im : {&ds.left, &ds.right, &gt}) {
    if (!im->ok()) {
      ds.error = im->error;
      return ds;
    }
  }
  ds.width = ds.left.width;
  ds.height = ds.left.height;
  for (const beeline::io::GreyImage* im : {&ds.right, &gt}) {
    if (im->width != ds.width || im->height != ds.height) {
      ds.error = ds.name + ": image sizes differ";
      return ds;
    }
  }
  const std::size_t n = pixel_count(ds.width, ds.height);
  ds.gt.assign(n, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i)
    if (gt.pixels[i] > 0) ds.gt[i] = static_cast<float>(gt.pixels[i]) / static_cast<float>(info.scale);
  for (int r = 0; r < region_count; ++r) {
    ds.region[r].assign(n, 0);
    beeline::io::GreyImage mask;
    if (info.masks) {
      mask = beeline::io::load_grey(dir + "derived/" + region_name(r) + ".pgm");
      if (!mask.ok()) {
        ds.error = mask.error;
        return ds;
      }
      if (mask.width != ds.width || mask.height != ds.height) {
        ds.error = ds.name + ": mask size differs";
        return ds;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const bool in_mask = !info.masks || mask.pixels[i] == 255;
      ds.region[r][i] = (in_mask && gt.pixels[i] > 0) ? 1 : 0;
    }
  }
  return ds;
}

// ------------------------------------------------------------ scoring

// Counts over one region; an estimate is valid when finite.
struct Score {
  std::size_t scored = 0;  // pixels in the region (with GT)
  std::size_t valid = 0;   // of those, with an estimate
  std::size_t bad = 0;     // of those valid, |d - gt| > threshold
  double sum_sq = 0.0;     // of the valid ones

  double density() const { return scored ? 100.0 * static_cast<double>(valid) / static_cast<double>(scored) : 0.0; }
  // Bad rate on the pixels with an estimate (the README's "error on the kept pixels").
  double bad_kept() const { return valid ? 100.0 * static_cast<double>(bad) / static_cast<double>(valid) : 0.0; }
  // Middlebury v3 style: a missing estimate counts as bad.
  double bad_missing_as_bad() const {
    return scored ? 100.0 * static_cast<double>(bad + scored - valid) / static_cast<double>(scored) : 0.0;
  }
  double rms() const { return valid ? std::sqrt(sum_sq / static_cast<double>(valid)) : 0.0; }
};

inline Score score_region(const std::vector<float>& est, const std::vector<float>& gt,
                          const std::vector<std::uint8_t>& region, double threshold) {
  Score s;
  for (std::size_t i = 0; i < est.size(); ++i) {
    if (!region[i]) continue;
    ++s.scored;
    if (!std::isfinite(est[i])) continue;
    ++s.valid;
    const double e = static_cast<double>(est[i]) - static_cast<double>(gt[i]);
    s.sum_sq += e * e;
    if (std::fabs(e) > threshold) ++s.bad;
  }
  return s;
}

struct Scores {
  Score region[region_count];
};

inline Scores score(const std::vector<float>& est, const Dataset& ds, double threshold = 1.0) {
  Scores s;
  for (int r = 0; r < region_count; ++r) s.region[r] = score_region(est, ds.gt, ds.region[r], threshold);
  return s;
}

// ------------------------------------------------------------ our matcher

// Capacity: the matcher's width is the image height after the transposition
// (at most 383 here); 64 disparities is the library's maximum. About 4.3 MB,
// hence on the heap.
using EvalMatcher = beeline::SadMatcher<512, 64>;

struct RunResult {
  std::vector<float> disparity;  // LEFT frame, px, NaN invalid
  beeline::Status status = beeline::Status::ok;
  double match_ms = 0.0;
};

// `beeline match LEFT RIGHT --axis x --window W --disparities N [--no-lr-check]`.
inline RunResult run_beeline(beeline::ImageView<const std::uint8_t> left, beeline::ImageView<const std::uint8_t> right,
                             int disparities, int window, bool lr_check, int lr_tolerance_q4 = beeline::disparity_one) {
  RunResult res;
  beeline::io::MatchingPair pair;
  res.status = beeline::io::prepare_pair(left, right, beeline::Axis::x, beeline::scharr_default_shift, pair);
  if (res.status != beeline::Status::ok) return res;
  beeline::MatchParams p;
  p.window = window;
  p.num_disparities = disparities;
  p.lr_check = lr_check;
  p.lr_tolerance_q4 = lr_tolerance_q4;
  auto matcher = std::make_unique<EvalMatcher>();
  res.status = matcher->configure(p, pair.width, pair.height);
  if (res.status != beeline::Status::ok) return res;
  std::vector<beeline::disparity_q4> disp(pixel_count(pair.width, pair.height));
  const beeline::ImageView<beeline::disparity_q4> dv{disp.data(), pair.width, pair.height};
  const auto t0 = std::chrono::steady_clock::now();
  res.status = matcher->match(pair.front_view(), pair.rear_view(), dv);
  res.match_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (res.status != beeline::Status::ok) return res;
  res.disparity = beeline::io::to_image_frame(dv, beeline::Axis::x, left.width, left.height);
  return res;
}

inline RunResult run_beeline(const Dataset& ds, int window, bool lr_check) {
  return run_beeline(ds.left.view(), ds.right.view(), ds.disparities, window, lr_check);
}

// ------------------------------------------------------------ KITTI 2012, frame 000070

// The pair's disparities reach 147 px (GT) and the benchmark searches
// 0..255, beyond the matcher's 64. We match a half-resolution pair (2x2 box
// mean, 620 x 188, d 0..63 = 0..126 px full resolution, which covers the
// whole disp_noc range 4.67..123.04) and score the doubled estimate of
// the half-resolution pixel (x / 2, y / 2) at every full-resolution GT pixel.
struct Kitti {
  int width = 0, height = 0;            // full resolution
  beeline::io::GreyImage left, right;   // full resolution
  std::vector<float> gt_noc, gt_occ;    // px, NaN = no GT
  std::string error;
  bool ok() const noexcept { return error.empty(); }
};

inline bool load_u16(const std::string& path, int& w, int& h, std::vector<std::uint16_t>& out, std::string& error) {
  int c = 0;
  stbi_us* p = stbi_load_16(path.c_str(), &w, &h, &c, 1);
  if (!p) {
    const char* why = stbi_failure_reason();
    error = path + ": cannot read 16-bit image (" + (why ? why : "unknown") + ")";
    return false;
  }
  out.assign(p, p + pixel_count(w, h));
  stbi_image_free(p);
  return true;
}

inline Kitti load_kitti(const std::string& data_dir) {
  Kitti k;
  const std::string dir = data_dir + "/stereo/kitti2012_stereo_000070/";
  k.left = beeline::io::load_grey(dir + "image_0/000070_10.png");
  k.right = beeline::io::load_grey(dir + "image_1/000070_10.png");
  if (!k.left.ok() || !k.right.ok()) {
    k.error = k.left.ok() ? k.right.error : k.left.error;
    return k;
  }
  k.width = k.left.width;
  k.height = k.left.height;
  if (k.right.width != k.width || k.right.height != k.height) {
    k.error = "kitti: image sizes differ";
    return k;
  }
  const char* names[2] = {"disp_noc/000070_10.png", "disp_occ/000070_10.png"};
  std::vector<float>* outs[2] = {&k.gt_noc, &k.gt_occ};
  for (int i = 0; i < 2; ++i) {
    int w = 0, h = 0;
    std::vector<std::uint16_t> raw;
    if (!load_u16(dir + names[i], w, h, raw, k.error)) return k;
    if (w != k.width || h != k.height) {
      k.error = std::string("kitti: size of ") + names[i];
      return k;
    }
    outs[i]->assign(raw.size(), std::numeric_limits<float>::quiet_NaN());
    for (std::size_t j = 0; j < raw.size(); ++j)
      if (raw[j] > 0) (*outs[i])[j] = static_cast<float>(raw[j]) / 256.0f;
  }
  return k;
}

// 2x2 box mean (rounded), dropping an odd last row or column.
inline beeline::io::GreyImage half(const beeline::io::GreyImage& in) {
  beeline::io::GreyImage out;
  out.width = in.width / 2;
  out.height = in.height / 2;
  out.pixels.resize(pixel_count(out.width, out.height));
  const auto iw = static_cast<std::size_t>(in.width);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const std::size_t i = 2 * static_cast<std::size_t>(y) * iw + 2 * static_cast<std::size_t>(x);
      const int s = in.pixels[i] + in.pixels[i + 1] + in.pixels[i + iw] + in.pixels[i + iw + 1];
      out.pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) + static_cast<std::size_t>(x)] =
          static_cast<std::uint8_t>((s + 2) / 4);
    }
  }
  return out;
}

// A half-resolution estimate (px at half resolution) at full resolution:
// doubled, nearest pixel; the odd last column/row (if any) gets none.
inline std::vector<float> upsample2(const std::vector<float>& est, int hw, int hh, int w, int h) {
  std::vector<float> out(pixel_count(w, h), std::numeric_limits<float>::quiet_NaN());
  for (int y = 0; y < h && y / 2 < hh; ++y) {
    for (int x = 0; x < w && x / 2 < hw; ++x) {
      out[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] =
          2.0f * est[static_cast<std::size_t>(y / 2) * static_cast<std::size_t>(hw) + static_cast<std::size_t>(x / 2)];
    }
  }
  return out;
}

inline std::vector<std::uint8_t> finite_mask(const std::vector<float>& v) {
  std::vector<std::uint8_t> m(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) m[i] = std::isfinite(v[i]) ? 1 : 0;
  return m;
}

struct KittiScores {
  Score noc, occ;  // threshold 3 px: bad_kept() is Out-Noc / Out-All on kept pixels
};

inline KittiScores score_kitti(const std::vector<float>& full_res_est, const Kitti& k, double threshold = 3.0) {
  return {score_region(full_res_est, k.gt_noc, finite_mask(k.gt_noc), threshold),
          score_region(full_res_est, k.gt_occ, finite_mask(k.gt_occ), threshold)};
}

constexpr int kitti_half_disparities = 64;

inline RunResult run_beeline_kitti_half(const Kitti& k, int window, bool lr_check) {
  const beeline::io::GreyImage l = half(k.left), r = half(k.right);
  RunResult res = run_beeline(l.view(), r.view(), kitti_half_disparities, window, lr_check);
  if (res.status == beeline::Status::ok) res.disparity = upsample2(res.disparity, l.width, l.height, k.width, k.height);
  return res;
}

}  // namespace beeline_eval
