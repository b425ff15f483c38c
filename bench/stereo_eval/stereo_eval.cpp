// stereo_eval DATA_DIR: accuracy of beeline's SAD matcher on the real
// Middlebury pairs (and KITTI 2012 frame 70 at half resolution), side by side
// with OpenCV's StereoBM, as markdown tables.
//
// Ours: exactly `beeline match --axis x --window 9 --disparities N`
// (tests/data/stereo_eval.hpp), with and without the built-in bidirectional
// check (tolerance 1 px). StereoBM: blockSize 9, its own default prefilter
// (XSOBEL, cap 31), textureThreshold 0, uniquenessRatio 0, speckle filter
// off, disp12MaxDiff off; numDisparities rounded up to a multiple of 16
// (16 / 32 / 64); left-right check in two passes (right view = both images
// mirrored and swapped), tolerance 1 px. Scoring per the data README:
// bad-1.0 over nonocc / all / disc (== 255) with GT > 0, on pixels with an
// estimate ("kept"), plus density and RMS.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "stereo_eval.hpp"

namespace {

using beeline_eval::Score;
using beeline_eval::Scores;

constexpr int window = 9;

int round_up16(int n) { return (n + 15) / 16 * 16; }

cv::Mat as_mat(const beeline::io::GreyImage& im) {
  // OpenCV does not write through this header: compute() takes InputArray.
  return cv::Mat(im.height, im.width, CV_8UC1, const_cast<std::uint8_t*>(im.pixels.data()));
}

cv::Mat bm_compute(const cv::Mat& left, const cv::Mat& right, int num_disparities) {
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(num_disparities, window);
  bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);  // the default, stated
  bm->setTextureThreshold(0);
  bm->setUniquenessRatio(0);
  bm->setSpeckleWindowSize(0);
  bm->setSpeckleRange(0);
  bm->setDisp12MaxDiff(-1);
  bm->setMinDisparity(0);
  cv::Mat disp;
  bm->compute(left, right, disp);
  return disp;  // CV_16S, Q4, invalid < 0
}

struct BmResult {
  std::vector<float> plain, checked;  // px, NaN invalid
  double ms = 0.0;                    // one pass
};

BmResult run_bm(const beeline::io::GreyImage& left_im, const beeline::io::GreyImage& right_im, int num_disparities) {
  const cv::Mat left = as_mat(left_im), right = as_mat(right_im);
  const auto t0 = std::chrono::steady_clock::now();
  const cv::Mat dl = bm_compute(left, right, num_disparities);
  const auto t1 = std::chrono::steady_clock::now();
  cv::Mat lf, rf;
  cv::flip(left, lf, 1);
  cv::flip(right, rf, 1);
  const cv::Mat drf = bm_compute(rf, lf, num_disparities);  // right view, mirrored
  const int w = left.cols, h = left.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  BmResult res;
  res.ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  res.plain.assign(beeline_eval::pixel_count(w, h), nan);
  res.checked = res.plain;
  for (int y = 0; y < h; ++y) {
    const auto* l = dl.ptr<std::int16_t>(y);
    const auto* r = drf.ptr<std::int16_t>(y);
    for (int x = 0; x < w; ++x) {
      const int v = l[x];
      if (v < 0) continue;
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      res.plain[i] = static_cast<float>(v) / 16.0f;
      // Right pixel xr = x - round(d) has the mirrored right-view disparity at W - 1 - xr.
      const int xr = x - ((v + 8) >> 4);
      if (xr < 0) continue;
      const int rv = r[w - 1 - xr];
      if (rv < 0 || std::abs(v - rv) > 16) continue;
      res.checked[i] = res.plain[i];
    }
  }
  return res;
}

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

// "a / b / c" of bad_kept over nonocc / all / disc (disc and all "-" without masks).
std::string bad3(const Scores& s, bool masks) {
  std::string out = fmt("%.1f", s.region[beeline_eval::nonocc].bad_kept());
  out += masks ? fmt(" / %.1f", s.region[beeline_eval::all].bad_kept()) : std::string(" / -");
  out += masks ? fmt(" / %.1f", s.region[beeline_eval::disc].bad_kept()) : std::string(" / -");
  return out;
}

struct Row {
  std::string name;
  bool masks = false;
  int n_ours = 0, n_bm = 0;
  Scores ours, ours_lr, bm, bm_lr;
  Score ours_common, bm_common;  // no LR, nonocc, on the pixels where both have an estimate
  double ours_ms = 0.0, bm_ms = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: stereo_eval DATA_DIR   (the folder holding stereo/)\n");
    return 2;
  }
  const std::string data_dir = argv[1];
  std::vector<Row> rows;
  for (const beeline_eval::SetInfo& info : beeline_eval::middlebury_sets()) {
    const beeline_eval::Dataset ds = beeline_eval::load_middlebury(data_dir, info);
    if (!ds.ok()) {
      std::fprintf(stderr, "stereo_eval: %s\n", ds.error.c_str());
      return 1;
    }
    Row row;
    row.name = ds.name;
    row.masks = ds.masks;
    row.n_ours = ds.disparities;
    row.n_bm = round_up16(ds.disparities);
    const beeline_eval::RunResult plain = beeline_eval::run_beeline(ds, window, false);
    const beeline_eval::RunResult lr = beeline_eval::run_beeline(ds, window, true);
    if (plain.status != beeline::Status::ok || lr.status != beeline::Status::ok) {
      std::fprintf(stderr, "stereo_eval: %s: matcher: %s\n", ds.name.c_str(),
                   beeline::to_string(plain.status != beeline::Status::ok ? plain.status : lr.status));
      return 1;
    }
    row.ours = beeline_eval::score(plain.disparity, ds);
    row.ours_lr = beeline_eval::score(lr.disparity, ds);
    row.ours_ms = lr.match_ms;
    const BmResult bm = run_bm(ds.left, ds.right, row.n_bm);
    row.bm = beeline_eval::score(bm.plain, ds);
    row.bm_lr = beeline_eval::score(bm.checked, ds);
    row.bm_ms = bm.ms;
    {
      std::vector<std::uint8_t> common = ds.region[beeline_eval::nonocc];
      for (std::size_t i = 0; i < common.size(); ++i)
        if (!std::isfinite(plain.disparity[i]) || !std::isfinite(bm.plain[i])) common[i] = 0;
      row.ours_common = beeline_eval::score_region(plain.disparity, ds.gt, common, 1.0);
      row.bm_common = beeline_eval::score_region(bm.plain, ds.gt, common, 1.0);
    }
    rows.push_back(row);
  }

  using beeline_eval::nonocc;
  std::printf("### Middlebury, window 9: bad-1.0 (%%) nonocc / all / disc, on pixels with an estimate\n\n");
  std::printf("| set | d range (ours / BM) | beeline, no LR | beeline LR: density nonocc / bad-1 kept | "
              "StereoBM, no LR | StereoBM 2-pass LR: density nonocc / bad-1 kept |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf("| %s | 0..%d / 0..%d | %s | %.1f %% / %s | %s | %.1f %% / %s |\n", r.name.c_str(), r.n_ours - 1,
                r.n_bm - 1, bad3(r.ours, r.masks).c_str(), r.ours_lr.region[nonocc].density(),
                bad3(r.ours_lr, r.masks).c_str(), bad3(r.bm, r.masks).c_str(), r.bm_lr.region[nonocc].density(),
                bad3(r.bm_lr, r.masks).c_str());
  }
  std::printf("\nsawtooth and map have no masks: every column is GT > 0 (occlusions included).\n");

  std::printf("\n### nonocc details: density (%%), RMS (px, kept pixels), bad-1.0 counting a missing estimate as bad "
              "(Middlebury v3)\n\n");
  std::printf("| set | beeline no LR: density / RMS / v3 bad | beeline LR: RMS / v3 bad | "
              "StereoBM no LR: density / RMS / v3 bad | StereoBM LR: RMS / v3 bad | no LR, both valid: beeline / BM | match ms (ours LR, 1 thread / BM 1 pass, OpenCV threads) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    const Score& a = r.ours.region[nonocc];
    const Score& b = r.ours_lr.region[nonocc];
    const Score& c = r.bm.region[nonocc];
    const Score& d = r.bm_lr.region[nonocc];
    std::printf("| %s | %.1f / %.2f / %.1f | %.2f / %.1f | %.1f / %.2f / %.1f | %.2f / %.1f | %.1f / %.1f | %.1f / %.1f |\n",
                r.name.c_str(), a.density(), a.rms(), a.bad_missing_as_bad(), b.rms(), b.bad_missing_as_bad(),
                c.density(), c.rms(), c.bad_missing_as_bad(), d.rms(), d.bad_missing_as_bad(), r.ours_common.bad_kept(),
                r.bm_common.bad_kept(), r.ours_ms, r.bm_ms);
  }

  // KITTI 2012 frame 70 at half resolution (d 0..63 half-res = 0..126 px).
  const beeline_eval::Kitti k = beeline_eval::load_kitti(data_dir);
  if (!k.ok()) {
    std::fprintf(stderr, "stereo_eval: %s\n", k.error.c_str());
    return 1;
  }
  const beeline_eval::RunResult kp = beeline_eval::run_beeline_kitti_half(k, window, false);
  const beeline_eval::RunResult kl = beeline_eval::run_beeline_kitti_half(k, window, true);
  if (kp.status != beeline::Status::ok || kl.status != beeline::Status::ok) {
    std::fprintf(stderr, "stereo_eval: kitti: matcher failed\n");
    return 1;
  }
  const beeline::io::GreyImage hl = beeline_eval::half(k.left), hr = beeline_eval::half(k.right);
  const BmResult kb = run_bm(hl, hr, beeline_eval::kitti_half_disparities);
  const auto up = [&](const std::vector<float>& v) {
    return beeline_eval::upsample2(v, hl.width, hl.height, k.width, k.height);
  };
  const beeline_eval::KittiScores s[4] = {
      beeline_eval::score_kitti(kp.disparity, k), beeline_eval::score_kitti(kl.disparity, k),
      beeline_eval::score_kitti(up(kb.plain), k), beeline_eval::score_kitti(up(kb.checked), k)};
  const char* names[4] = {"beeline, no LR", "beeline, LR", "StereoBM, no LR", "StereoBM, 2-pass LR"};
  std::printf("\n### KITTI 2012 000070, matched at half resolution (620x188, d 0..63 = 0..126 px), "
              "window 9, scored at full resolution\n\n");
  std::printf("| matcher | density noc | Out-Noc (3 px, kept) | Out-Noc (missing = bad) | Out-All (3 px, kept) | "
              "RMS noc (px, kept) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (int i = 0; i < 4; ++i) {
    std::printf("| %s | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.2f |\n", names[i], s[i].noc.density(),
                s[i].noc.bad_kept(), s[i].noc.bad_missing_as_bad(), s[i].occ.bad_kept(), s[i].noc.rms());
  }
  return 0;
}
