// Faults end to end in the core: the frame checks (health/frame_check.hpp)
// on images generated here, the pipeline with its checks (pipeline.hpp), the
// estimate's validity and reason (health/estimate.hpp) and the IMU sample
// check (health/imu_check.hpp). The references are written here: plain
// loops for the statistics, the published FNV-1a test vectors for the hash,
// the plane's disparities from tests/plane_synth.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "beeline/geometry/rays_generate.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/health/estimate.hpp"
#include "beeline/health/fault.hpp"
#include "beeline/health/frame_check.hpp"
#include "beeline/health/imu_check.hpp"
#include "beeline/pipeline.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/sim/texture.hpp"
#include "plane_synth.hpp"

namespace {

using beeline::Fault;
using beeline::FaultCamera;
using beeline::FrameCheck;
using beeline::FrameCheckParams;
using beeline::FrameHealth;
using beeline::FramePair;
using beeline::Status;
using Image = std::vector<std::uint8_t>;
using View = beeline::ImageView<const std::uint8_t>;

constexpr int w = 200, h = 288;  // the remapped size of Table 1

Image filled(std::uint8_t v, int width = w, int height = h) {
  return Image(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), v);
}

// Uniform noise 0..255 (its own generator, not the library's).
Image noise(std::uint32_t seed, int width = w, int height = h) {
  std::mt19937 g(seed);
  std::uniform_int_distribution<int> u(0, 255);
  Image img(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (auto& p : img) p = static_cast<std::uint8_t>(u(g));
  return img;
}

// A textured image at mid grey (levels 64..191), so that a gain of 1.5 does not clip.
Image texture(std::uint32_t seed) {
  Image img = noise(seed);
  for (auto& p : img) p = static_cast<std::uint8_t>(64 + p / 2);
  return img;
}

Image scaled(const Image& img, double gain) {
  Image out(img.size());
  for (std::size_t i = 0; i < img.size(); ++i)
    out[i] = static_cast<std::uint8_t>(std::min(255.0, std::round(img[i] * gain)));
  return out;
}

View view(const Image& img, int width = w, int height = h) { return {img.data(), width, height}; }

FrameCheck configured(const FrameCheckParams& p = {}) {
  FrameCheck fc;
  EXPECT_EQ(fc.configure(p), Status::ok);
  return fc;
}

Fault images(FrameCheck& fc, const Image& f, const Image& r, FrameHealth& out) {
  out = FrameHealth{};
  return fc.check_images(view(f), view(r), out);
}

std::uint32_t fnv1a_reference(const std::uint8_t* p, std::size_t n) {
  std::uint32_t x = 2166136261u;
  for (std::size_t i = 0; i < n; ++i) x = (x ^ p[i]) * 16777619u;
  return x;
}

// ------------------------------------------------------------ statistics

TEST(FrameStats, MatchPlainLoopsAndTheFnv1aTestVectors) {
  // The published 32-bit FNV-1a values: "a" -> 0xe40c292c, "foobar" -> 0xbf9cf968.
  const std::uint8_t a[] = {'a'};
  const std::uint8_t foobar[] = {'f', 'o', 'o', 'b', 'a', 'r'};
  beeline::ImageStats s;
  ASSERT_EQ(beeline::image_stats(View{a, 1, 1}, 8, 250, s), Status::ok);
  EXPECT_EQ(s.hash, 0xe40c292cu);
  ASSERT_EQ(beeline::image_stats(View{foobar, 3, 2}, 8, 250, s), Status::ok);  // row by row
  EXPECT_EQ(s.hash, 0xbf9cf968u);
  // A padded view: the padding is not part of the image.
  std::vector<std::uint8_t> padded(10 * 7, 0);
  std::mt19937 g(5);
  for (auto& p : padded) p = static_cast<std::uint8_t>(g());
  const View v{padded.data(), 7, 10 - 3, 10};  // 7 x 7 with stride 10
  ASSERT_EQ(beeline::image_stats(v, 20, 230, s), Status::ok);
  std::vector<std::uint8_t> packed;
  double sum = 0, tex = 0;
  long black = 0, sat = 0;
  for (int k = 0; k < v.height; ++k)
    for (int c = 0; c < v.width; ++c) {
      const int p = v(c, k);
      packed.push_back(static_cast<std::uint8_t>(p));
      sum += p;
      black += p <= 20;
      sat += p >= 230;
      if (k > 0) tex += std::abs(p - v(c, k - 1));
    }
  EXPECT_EQ(s.hash, fnv1a_reference(packed.data(), packed.size()));
  EXPECT_EQ(s.pixels, 49);
  EXPECT_EQ(static_cast<double>(s.sum), sum);
  EXPECT_EQ(s.black, black);
  EXPECT_EQ(s.saturated, sat);
  EXPECT_EQ(static_cast<double>(s.texture_sum), tex);
  EXPECT_EQ(s.texture_steps, 42);
  EXPECT_EQ(s.mean_q4(), static_cast<std::int64_t>(std::floor(sum * 16 / 49)));
  EXPECT_EQ(s.texture_q4(), static_cast<std::int64_t>(std::floor(tex * 16 / 42)));
  // Bad views are Status errors, and nothing is written.
  beeline::ImageStats untouched;
  untouched.pixels = 77;
  EXPECT_EQ(beeline::image_stats(View{nullptr, 3, 3}, 8, 250, untouched), Status::null_buffer);
  EXPECT_EQ(beeline::image_stats(View{a, 0, 1}, 8, 250, untouched), Status::zero_size);
  EXPECT_EQ(untouched.pixels, 77);
}

TEST(FrameCheckParams, OutOfRangeThresholdsAreRefused) {
  FrameCheck fc;
  FrameCheckParams p;
  EXPECT_EQ(fc.configure(p), Status::ok);
  p.black_level = 250;  // not below the saturation level
  EXPECT_EQ(fc.configure(p), Status::bad_parameter);
  p = FrameCheckParams{};
  p.max_gain_percent = 99;
  EXPECT_EQ(fc.configure(p), Status::bad_parameter);
  p = FrameCheckParams{};
  p.min_valid_permille = 1001;
  EXPECT_EQ(fc.configure(p), Status::bad_parameter);
  p = FrameCheckParams{};
  p.black_permille = 0;
  EXPECT_EQ(fc.configure(p), Status::bad_parameter);
  EXPECT_EQ(fc.params().black_permille, FrameCheckParams{}.black_permille) << "a refused set keeps the old one";
}

// ------------------------------------------------------------ frames

TEST(FrameCheckImages, BlackSaturatedAndTexturelessFrames) {
  FrameHealth hl;
  const Image tex = texture(1), tex2 = texture(2);
  {
    FrameCheck fc = configured();
    EXPECT_EQ(images(fc, filled(0), filled(0), hl), Fault::black);
    EXPECT_EQ(hl.camera, FaultCamera::both);
    EXPECT_FALSE(hl.ok());
    EXPECT_TRUE(hl.images_checked);
    EXPECT_EQ(hl.front.black, w * h);
  }
  {
    FrameCheck fc = configured();
    EXPECT_EQ(images(fc, tex, filled(3), hl), Fault::black) << "a dark rear camera (lens cap)";
    EXPECT_EQ(hl.camera, FaultCamera::rear);
  }
  {
    FrameCheck fc = configured();
    EXPECT_EQ(images(fc, filled(255), filled(255), hl), Fault::saturated);
    EXPECT_EQ(hl.camera, FaultCamera::both);
    EXPECT_EQ(images(fc, filled(255), tex, hl), Fault::saturated);
    EXPECT_EQ(hl.camera, FaultCamera::front);
  }
  {
    FrameCheck fc = configured();
    EXPECT_EQ(images(fc, filled(128), filled(128), hl), Fault::textureless);
    EXPECT_EQ(hl.camera, FaultCamera::both);
    EXPECT_EQ(hl.front.texture_q4(), 0);
  }
  {
    // Texture passes; so do new frames of it (noise differs frame to frame).
    FrameCheck fc = configured();
    EXPECT_EQ(images(fc, tex, tex2, hl), Fault::none);
    EXPECT_TRUE(hl.ok());
    EXPECT_EQ(images(fc, texture(3), texture(4), hl), Fault::none);
    EXPECT_EQ(images(fc, noise(5), noise(6), hl), Fault::none);
  }
  // Just at and just off each threshold, the shares counted by hand.
  {
    FrameCheckParams p;
    FrameCheck fc = configured(p);
    Image almost = tex;  // 95 % black exactly: black
    const std::size_t n_black = static_cast<std::size_t>(w * h) * 950 / 1000;
    std::fill(almost.begin(), almost.begin() + static_cast<std::ptrdiff_t>(n_black), std::uint8_t{0});
    EXPECT_EQ(images(fc, almost, tex2, hl), Fault::black);
    almost[n_black - 1] = 100;  // one pixel fewer: not black (and not textureless: the texture part remains)
    EXPECT_NE(images(fc, almost, tex2, hl), Fault::black);
  }
}

TEST(FrameCheckImages, TheSameFrameAgainIsFrozen) {
  FrameHealth hl;
  const Image f1 = texture(11), r1 = texture(12), f2 = texture(13), r2 = texture(14);
  FrameCheck fc = configured();
  EXPECT_EQ(images(fc, f1, r1, hl), Fault::none);
  EXPECT_EQ(images(fc, f1, r1, hl), Fault::frozen);  // both cameras repeat
  EXPECT_EQ(hl.camera, FaultCamera::both);
  EXPECT_EQ(images(fc, f2, r1, hl), Fault::frozen);  // the rear camera still repeats
  EXPECT_EQ(hl.camera, FaultCamera::rear);
  EXPECT_EQ(images(fc, f2, r2, hl), Fault::frozen);  // now the front repeats
  EXPECT_EQ(hl.camera, FaultCamera::front);
  EXPECT_EQ(images(fc, f1, r1, hl), Fault::none);    // each frame against the one before
  // One pixel changed is a new frame.
  Image f1b = f1;
  f1b[12345] = static_cast<std::uint8_t>(f1b[12345] ^ 1);
  EXPECT_EQ(images(fc, f1b, r2, hl), Fault::none);
  // A repeated black frame is black, not frozen (the first reason wins).
  EXPECT_EQ(images(fc, filled(0), r1, hl), Fault::black);
  EXPECT_EQ(images(fc, filled(0), r2, hl), Fault::black);
  // reset() forgets the previous frame; check_frozen = false never reports it.
  EXPECT_EQ(images(fc, f1, r1, hl), Fault::none);
  fc.reset();
  EXPECT_EQ(images(fc, f1, r1, hl), Fault::none);
  FrameCheckParams p;
  p.check_frozen = false;
  FrameCheck off = configured(p);
  EXPECT_EQ(images(off, f1, r1, hl), Fault::none);
  EXPECT_EQ(images(off, f1, r1, hl), Fault::none);
}

TEST(FrameCheckImages, GainJumpBetweenTheCameras) {
  FrameHealth hl;
  const Image f = texture(21);
  FrameCheck fc = configured();
  // The reference ratio, from plain sums of what is compared.
  const Image r15 = scaled(texture(22), 1.5);
  double sf = 0, sr = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    sf += f[i];
    sr += r15[i];
  }
  ASSERT_GT(sr / sf, 1.4);
  EXPECT_EQ(images(fc, f, r15, hl), Fault::gain_mismatch);
  EXPECT_EQ(hl.camera, FaultCamera::rear) << "the brighter camera";
  EXPECT_EQ(images(fc, scaled(texture(23), 1.5), texture(24), hl), Fault::gain_mismatch);
  EXPECT_EQ(hl.camera, FaultCamera::front);
  EXPECT_EQ(images(fc, scaled(texture(25), 0.6), texture(26), hl), Fault::gain_mismatch);
  EXPECT_EQ(hl.camera, FaultCamera::rear);
  EXPECT_EQ(images(fc, texture(27), scaled(texture(28), 1.1), hl), Fault::none) << "within 1.25";
  FrameCheckParams p;
  p.max_gain_percent = 160;
  FrameCheck lax = configured(p);
  EXPECT_EQ(images(lax, f, r15, hl), Fault::none);
}

TEST(FrameCheckImages, BadViewsArePipelineErrors) {
  FrameHealth hl;
  FrameCheck fc = configured();
  const Image a = texture(1), small = filled(100, 10, 10);
  EXPECT_EQ(fc.check_images(view(a), View{nullptr, w, h}, hl), Fault::pipeline_error);
  EXPECT_EQ(hl.status, Status::null_buffer);
  hl = FrameHealth{};
  EXPECT_EQ(fc.check_images(view(a), view(small, 10, 10), hl), Fault::pipeline_error);
  EXPECT_EQ(hl.status, Status::size_mismatch);
}

// ------------------------------------------------------------ arrival and timestamps

TEST(FrameCheckArrival, MissingFramesAndTimestampsThatGoBackwards) {
  const Image f = texture(1), r = texture(2);
  FrameCheck fc = configured();
  FrameHealth hl;
  FramePair p;
  EXPECT_EQ(fc.check_arrival(p, hl), Fault::no_frame);
  EXPECT_EQ(hl.camera, FaultCamera::both);
  p.front = view(f);
  EXPECT_EQ(fc.check_arrival(p, hl), Fault::missing);
  EXPECT_EQ(hl.camera, FaultCamera::rear);
  p.front = View{};
  p.rear = view(r);
  EXPECT_EQ(fc.check_arrival(p, hl), Fault::missing);
  EXPECT_EQ(hl.camera, FaultCamera::front);

  p.front = view(f);
  p.has_timestamps = true;
  const std::int64_t ms = 1000000;
  auto at = [&](std::int64_t tf, std::int64_t tr) {
    p.front_timestamp_ns = tf;
    p.rear_timestamp_ns = tr;
    return fc.check_arrival(p, hl);
  };
  EXPECT_EQ(at(100 * ms, 100 * ms), Fault::none);
  EXPECT_TRUE(hl.ok());
  EXPECT_EQ(at(133 * ms, 133 * ms + 40000), Fault::none);
  EXPECT_EQ(at(133 * ms, 166 * ms), Fault::timestamp_repeated);  // the front delivered its frame again
  EXPECT_EQ(hl.camera, FaultCamera::front);
  EXPECT_EQ(at(200 * ms, 150 * ms), Fault::timestamp_backwards);
  EXPECT_EQ(hl.camera, FaultCamera::rear);
  EXPECT_EQ(at(233 * ms, 233 * ms), Fault::none) << "judged against the frame before, so flagged once";
  EXPECT_EQ(at(100 * ms, 100 * ms), Fault::timestamp_backwards);  // a clock reset
  EXPECT_EQ(hl.camera, FaultCamera::both);
  EXPECT_EQ(at(133 * ms, 133 * ms), Fault::none);
  // A missing frame is reported first, and the camera that came still updates its clock.
  p.rear = View{};
  EXPECT_EQ(at(166 * ms, 0), Fault::missing);
  p.rear = view(r);
  EXPECT_EQ(at(166 * ms, 200 * ms), Fault::timestamp_repeated);
  EXPECT_EQ(hl.camera, FaultCamera::front);
  // Without timestamps, or with the check off, only arrival counts.
  p.has_timestamps = false;
  EXPECT_EQ(at(0, 0), Fault::none);
  FrameCheckParams off;
  off.check_timestamps = false;
  FrameCheck fo = configured(off);
  p.has_timestamps = true;
  EXPECT_EQ(fo.check_arrival(p, hl), Fault::none);
  EXPECT_EQ(fo.check_arrival(p, hl), Fault::none);
}

// ------------------------------------------------------------ disparity

TEST(FrameCheckDisparity, TooFewMatches) {
  std::vector<beeline::disparity_q4> d(static_cast<std::size_t>(w * h), beeline::disparity_no_texture);
  const beeline::ImageView<const beeline::disparity_q4> dv{d.data(), w, h};
  FrameCheck fc = configured();
  FrameHealth hl;
  EXPECT_EQ(fc.check_disparity(dv, hl), Fault::too_few_matches);
  EXPECT_EQ(hl.valid_px, 0);
  EXPECT_EQ(hl.matchable_px, w * h);
  std::fill(d.begin(), d.end(), beeline::disparity_border);  // nothing matchable at all
  hl = FrameHealth{};
  EXPECT_EQ(fc.check_disparity(dv, hl), Fault::too_few_matches);
  EXPECT_EQ(hl.matchable_px, 0);
  // 2 % of the matchable pixels valid: enough; one fewer: not.
  std::fill(d.begin(), d.end(), beeline::disparity_lr_mismatch);
  for (int c = 0; c < w; ++c) d[static_cast<std::size_t>(c)] = beeline::disparity_border;  // row 0: border
  const int matchable = w * (h - 1);
  const int need = (matchable * 20 + 999) / 1000;
  for (int i = 0; i < need; ++i) d[static_cast<std::size_t>(w + i)] = 40;
  hl = FrameHealth{};
  EXPECT_EQ(fc.check_disparity(dv, hl), Fault::none);
  EXPECT_EQ(hl.valid_px, need);
  EXPECT_EQ(hl.matchable_px, matchable);
  d[static_cast<std::size_t>(w)] = beeline::disparity_not_unique;
  hl = FrameHealth{};
  EXPECT_EQ(fc.check_disparity(dv, hl), Fault::too_few_matches);
}

// ------------------------------------------------------------ the pipeline with its checks

using SmallConfig = beeline::PipelineConfig<64, 96, 16>;
using SmallTable = beeline::RemapTableStorage<64, 96, 64 * 96 * 16>;
constexpr int raw_w = 320, raw_h = 240;

struct PipelineFixture {
  std::unique_ptr<SmallTable> front_table = std::make_unique<SmallTable>();
  std::unique_ptr<SmallTable> rear_table = std::make_unique<SmallTable>();
  std::unique_ptr<beeline::Pipeline<SmallConfig>> pipeline = std::make_unique<beeline::Pipeline<SmallConfig>>();
  PipelineFixture() {
    beeline::RemapCamera cam;
    cam.model = beeline::KannalaBrandt<double>::from_opencv_fisheye(75, 75, 159.5, 119.5, 0.01, -0.002, 0, 0);
    cam.raw_width = raw_w;
    cam.raw_height = raw_h;
    cam.R_body_cam = beeline::mounting_upright();
    beeline::RemapParams p;
    p.width = 64;
    p.height = 96;
    EXPECT_EQ(beeline::generate_remap_table(cam, p, *front_table), Status::ok);
    EXPECT_EQ(beeline::generate_remap_table(cam, p, *rear_table), Status::ok);
    EXPECT_EQ(pipeline->configure(front_table->view(), rear_table->view(), beeline::MatchParams{}), Status::ok);
  }
  // A textured pair: the rear the front moved along the rows (render_texture's convention).
  static Image raw(std::uint64_t seed, double dy = 0.0) { return beeline::sim::render_texture(seed, raw_w, raw_h, 0, dy); }
  static View rv(const Image& img) { return {img.data(), raw_w, raw_h}; }
  bool map_all_border() const {
    const auto d = pipeline->disparity();
    for (int k = 0; k < d.height; ++k)
      for (int c = 0; c < d.width; ++c)
        if (d(c, k) != beeline::disparity_border) return false;
    return true;
  }
};

TEST(PipelineChecks, AGoodPairIsBitExactWithTheUncheckedPath) {
  PipelineFixture fx;
  const Image f = fx.raw(7), r = fx.raw(7, 2.5);
  FrameCheck fc = configured();
  FrameHealth hl;
  FramePair pair{fx.rv(f), fx.rv(r), true, 1000, 1000};
  ASSERT_EQ(fx.pipeline->process(pair, fc, hl), Status::ok);
  EXPECT_EQ(hl.fault, Fault::none) << beeline::to_string(hl.fault);
  EXPECT_TRUE(hl.images_checked);
  EXPECT_TRUE(hl.disparity_checked);
  EXPECT_GT(hl.valid_px, hl.matchable_px / 2);
  const auto checked = fx.pipeline->disparity();
  std::vector<beeline::disparity_q4> copy;
  for (int k = 0; k < checked.height; ++k) copy.insert(copy.end(), checked.row(k), checked.row(k) + checked.width);
  ASSERT_EQ(fx.pipeline->process(fx.rv(f), fx.rv(r)), Status::ok);
  const auto plain = fx.pipeline->disparity();
  for (int k = 0; k < plain.height; ++k)
    for (int c = 0; c < plain.width; ++c) ASSERT_EQ(plain(c, k), copy[static_cast<std::size_t>(k * plain.width + c)]);
}

TEST(PipelineChecks, EachFaultSkipsTheRestAndLeavesNoStaleMap) {
  PipelineFixture fx;
  FrameCheck fc = configured();
  FrameHealth hl;
  std::int64_t t = 0;
  auto good = [&](std::uint64_t seed) {
    const Image f = fx.raw(seed), r = fx.raw(seed, 3.0);
    t += 33333333;
    ASSERT_EQ(fx.pipeline->process(FramePair{fx.rv(f), fx.rv(r), true, t, t}, fc, hl), Status::ok);
    ASSERT_EQ(hl.fault, Fault::none) << beeline::to_string(hl.fault);
    ASSERT_FALSE(fx.map_all_border());
  };
  // make(t): the faulty pair, given the timestamp t of the good frame just before it.
  auto bad = [&](auto make, Fault want, FaultCamera cam) {
    good(static_cast<std::uint64_t>(t / 1000 + 1));  // a fresh map first, so that staleness would show
    const FramePair p = make(t);
    EXPECT_EQ(fx.pipeline->process(p, fc, hl), Status::ok);
    EXPECT_EQ(hl.fault, want) << beeline::to_string(hl.fault);
    EXPECT_EQ(hl.camera, cam) << beeline::to_string(hl.camera);
    EXPECT_TRUE(fx.map_all_border()) << beeline::to_string(want) << ": the previous frame's map is still there";
    t += 33333333;  // past the faulty frame's timestamps
  };
  const Image black = filled(0, raw_w, raw_h), white = filled(255, raw_w, raw_h), grey = filled(128, raw_w, raw_h);
  const Image f = fx.raw(99), r = fx.raw(99, 3.0), r15 = scaled(r, 1.5);
  constexpr std::int64_t dt = 33333333;
  bad([&](std::int64_t t0) { return FramePair{fx.rv(black), fx.rv(black), true, t0 + dt, t0 + dt}; }, Fault::black,
      FaultCamera::both);
  bad([&](std::int64_t t0) { return FramePair{fx.rv(white), fx.rv(white), true, t0 + dt, t0 + dt}; },
      Fault::saturated, FaultCamera::both);
  bad([&](std::int64_t t0) { return FramePair{fx.rv(grey), fx.rv(grey), true, t0 + dt, t0 + dt}; },
      Fault::textureless, FaultCamera::both);
  bad([&](std::int64_t t0) { return FramePair{fx.rv(f), View{}, true, t0 + dt, 0}; }, Fault::missing,
      FaultCamera::rear);
  bad([&](std::int64_t t0) { return FramePair{fx.rv(f), fx.rv(r), true, t0 + dt, t0 - 1}; },
      Fault::timestamp_backwards, FaultCamera::rear);
  bad([&](std::int64_t t0) { return FramePair{fx.rv(f), fx.rv(r), true, t0, t0 + dt}; }, Fault::timestamp_repeated,
      FaultCamera::front);
  bad([&](std::int64_t t0) { return FramePair{fx.rv(f), fx.rv(r15), true, t0 + dt, t0 + dt}; },
      Fault::gain_mismatch, FaultCamera::rear);
  // Frozen: the same rear frame twice in a row, the front moving on.
  {
    const Image f1 = fx.raw(201), f2 = fx.raw(202), r1 = fx.raw(201, 3.0);
    t += 33333333;
    ASSERT_EQ(fx.pipeline->process(FramePair{fx.rv(f1), fx.rv(r1), true, t, t}, fc, hl), Status::ok);
    ASSERT_EQ(hl.fault, Fault::none);
    t += 33333333;
    ASSERT_EQ(fx.pipeline->process(FramePair{fx.rv(f2), fx.rv(r1), true, t, t + 1}, fc, hl), Status::ok);
    EXPECT_EQ(hl.fault, Fault::frozen);
    EXPECT_EQ(hl.camera, FaultCamera::rear);
    EXPECT_TRUE(fx.map_all_border());
  }
  // A stage's error: returned, and a pipeline_error.
  EXPECT_EQ(fx.pipeline->process(FramePair{View{f.data(), 100, 100}, fx.rv(r), false, 0, 0}, fc, hl),
            Status::table_mismatch);
  EXPECT_EQ(hl.fault, Fault::pipeline_error);
  EXPECT_EQ(hl.status, Status::table_mismatch);
  EXPECT_TRUE(fx.map_all_border());
  beeline::Pipeline<SmallConfig> unconfigured;
  EXPECT_EQ(unconfigured.process(FramePair{fx.rv(f), fx.rv(r), false, 0, 0}, fc, hl), Status::not_configured);
  EXPECT_EQ(hl.fault, Fault::pipeline_error);
}

// ------------------------------------------------------------ the estimate

TEST(StateEstimate, InvalidCarriesTheReasonAndNoValues) {
  beeline::PlaneEstimate<double> plane;
  plane.roll_rad = 0.1;
  plane.pitch_rad = -0.05;
  plane.height_m = 9.5;
  plane.points = 1234;
  FrameHealth ok;
  beeline::StateEstimate<double> e = beeline::make_estimate(ok, Status::ok, plane, 42);
  EXPECT_TRUE(e.valid);
  EXPECT_EQ(e.fault, Fault::none);
  EXPECT_EQ(e.height_m, 9.5);
  EXPECT_EQ(e.timestamp_ns, 42);
  // The next frame is frozen: the plane passed in (what the previous frame
  // gave) must not come out as this frame's estimate.
  FrameHealth frozen;
  frozen.fault = Fault::frozen;
  frozen.camera = FaultCamera::rear;
  e = beeline::make_estimate(frozen, Status::ok, plane, 43);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.fault, Fault::frozen);
  EXPECT_EQ(e.camera, FaultCamera::rear);
  EXPECT_TRUE(std::isnan(e.roll_rad) && std::isnan(e.pitch_rad) && std::isnan(e.height_m));
  EXPECT_EQ(e.timestamp_ns, 43);
  e = beeline::make_estimate(ok, Status::too_few_points, plane, 44);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.fault, Fault::fit_failed);
  EXPECT_EQ(e.status, Status::too_few_points);
  EXPECT_TRUE(std::isnan(e.height_m));
  for (double bad_h : {-1.0, 0.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    beeline::PlaneEstimate<double> p = plane;
    p.height_m = bad_h;
    e = beeline::make_estimate(ok, Status::ok, p, 45);
    EXPECT_FALSE(e.valid) << bad_h;
    EXPECT_EQ(e.fault, Fault::implausible_fit) << bad_h;
    EXPECT_TRUE(std::isnan(e.height_m));
  }
  beeline::PlaneEstimate<float> pf;
  pf.height_m = 3.0f;
  pf.roll_rad = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(beeline::make_estimate(ok, Status::ok, pf, 0).fault, Fault::implausible_fit);
  const beeline::StateEstimate<float> none{};
  EXPECT_FALSE(none.valid);
  EXPECT_EQ(none.fault, Fault::no_frame) << "an estimate nobody filled is not a measurement";
}

// RANSAC on a plane's disparities gives a valid estimate; on disparities
// by chance (uniform over the range) the fit may succeed but explains few of them.
TEST(StateEstimate, ChanceMatchesGiveFewInliers) {
  synth::Config cfg;
  cfg.noise_px = 0.2;
  auto rays = std::make_unique<beeline::RayTable<200, 288>>();
  ASSERT_EQ(beeline::generate_ray_table(cfg.rays, *rays), Status::ok);
  std::mt19937 gen(3);
  std::vector<beeline::disparity_q4> map;
  synth::render(cfg, synth::Pose{0.1, 0.05, 5.0}, gen, map);
  const beeline::ImageView<const beeline::disparity_q4> mv{map.data(), 200, 288};
  beeline::RansacResult<double> rr;
  const FrameHealth ok;
  Status s = beeline::fit_plane_ransac(mv, *rays, cfg.k(), beeline::RansacParams{}, rr);
  ASSERT_EQ(s, Status::ok);
  beeline::StateEstimate<double> e = beeline::make_estimate(ok, s, rr, 7);
  EXPECT_TRUE(e.valid) << beeline::to_string(e.fault);
  EXPECT_NEAR(e.height_m, 5.0, 0.1);
  std::uniform_int_distribution<int> u(0, 15 * 16);
  for (auto& d : map) d = static_cast<beeline::disparity_q4>(u(gen));
  s = beeline::fit_plane_ransac(mv, *rays, cfg.k(), beeline::RansacParams{}, rr);
  ASSERT_EQ(s, Status::ok) << "the fit itself does not notice";
  ASSERT_GT(rr.valid, 0);
  EXPECT_LT(static_cast<double>(rr.inliers) / rr.valid, 0.25);
  e = beeline::make_estimate(ok, s, rr, 8);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.fault, Fault::few_inliers);
  EXPECT_TRUE(std::isnan(e.height_m));
}

// ------------------------------------------------------------ IMU samples

TEST(ImuCheck, NanAndOutOfRangeSamples) {
  beeline::ImuMeasurement<double> m;
  m.gyro_rad_s[0] = 0.3;
  m.gyro_rad_s[1] = -1.2;
  EXPECT_EQ(beeline::check_imu(m), Fault::none);
  auto with_gyro = [&](int axis, double v) {
    beeline::ImuMeasurement<double> x = m;
    x.gyro_rad_s[axis] = v;
    return beeline::check_imu(x);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_EQ(with_gyro(axis, nan), Fault::imu_non_finite) << axis;
    EXPECT_EQ(with_gyro(axis, -inf), Fault::imu_non_finite) << axis;
    EXPECT_EQ(with_gyro(axis, 50.0), Fault::imu_out_of_range) << axis;
    EXPECT_EQ(with_gyro(axis, -beeline::ImuLimits<double>{}.max_rate_rad_s), Fault::imu_out_of_range) << "at full scale";
    EXPECT_EQ(with_gyro(axis, 30.0), Fault::none) << axis;
  }
  // A NaN beside an out-of-range value: non-finite is named.
  beeline::ImuMeasurement<double> both = m;
  both.gyro_rad_s[0] = 100.0;
  both.gyro_rad_s[2] = nan;
  EXPECT_EQ(beeline::check_imu(both), Fault::imu_non_finite);
  // The accelerometer only when it is given.
  beeline::ImuMeasurement<double> a = m;
  a.accel_m_s2[2] = nan;
  EXPECT_EQ(beeline::check_imu(a), Fault::none);
  a.has_accel = true;
  EXPECT_EQ(beeline::check_imu(a), Fault::imu_non_finite);
  a.accel_m_s2[2] = -9.81;
  EXPECT_EQ(beeline::check_imu(a), Fault::none);
  a.accel_m_s2[0] = 200.0;
  EXPECT_EQ(beeline::check_imu(a), Fault::imu_out_of_range);
  beeline::ImuLimits<double> tight;
  tight.max_rate_rad_s = 1.0;
  EXPECT_EQ(beeline::check_imu(m, tight), Fault::imu_out_of_range);
  beeline::ImuMeasurement<float> mf;
  mf.gyro_rad_s[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(beeline::check_imu(mf), Fault::imu_non_finite);
}

TEST(FaultNames, EveryCodeHasAName) {
  for (int i = 0; i <= static_cast<int>(Fault::imu_out_of_range); ++i) {
    const std::string n = beeline::to_string(static_cast<Fault>(i));
    EXPECT_NE(n, "unknown") << i;
    EXPECT_EQ(n.find_first_of(" ,\n"), std::string::npos) << n;
  }
  EXPECT_STREQ(beeline::to_string(FaultCamera::rear), "rear");
  EXPECT_EQ(FaultCamera::front | FaultCamera::rear, FaultCamera::both);
}

}  // namespace
