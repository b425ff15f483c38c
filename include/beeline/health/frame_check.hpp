// The health of one frame pair, checked in three steps around the pipeline
// (Pipeline::process(FramePair, FrameCheck&, FrameHealth&) in pipeline.hpp
// calls them in order; a caller may call them itself):
//
//   check_arrival    before the pipeline: both frames there (Fault::missing,
//                    no_frame), each camera's timestamp after its previous
//                    one (timestamp_backwards, timestamp_repeated).
//   check_images     on the remapped pair (both views of the same scene, so
//                    their statistics compare): black, saturated,
//                    textureless, frozen (identical to that camera's
//                    previous image: a 32-bit FNV-1a hash of every pixel),
//                    gain_mismatch (the ratio of the two mean levels).
//   check_disparity  on the disparity map: too_few_matches when the share of
//                    valid disparities among the matchable pixels (those not
//                    marked border) is below min_valid_permille.
//
// Each step reports the first fault it finds, in the order above (so a black
// frame, which also repeats, is black rather than frozen), and the camera it
// was seen on. Every frame updates the state (the previous timestamps and
// hashes) whatever its verdict: each frame is judged against the one before,
// so a camera whose clock steps back once is flagged once, and a frozen
// camera on every repeat.
//
// Integer arithmetic only, no heap, one pass over each remapped image (about
// five operations per pixel); the state is the previous timestamp and hash
// of each camera.
#pragma once

#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/health/fault.hpp"

namespace beeline {

// A frame pair as the cameras delivered it.
struct FramePair {
  ImageView<const std::uint8_t> front;  // data == nullptr: the frame did not arrive
  ImageView<const std::uint8_t> rear;
  bool has_timestamps = false;  // false: the timestamps are not checked
  std::int64_t front_timestamp_ns = 0;  // start of exposure (libcamera's SensorTimestamp)
  std::int64_t rear_timestamp_ns = 0;
};

// Thresholds. Levels are grey levels (0..255); shares are per mille; the
// texture is in 1/16 grey level per pixel step along the matching axis.
struct FrameCheckParams {
  int black_level = 8;            // a pixel at or below this is black
  int black_permille = 950;       // at least this share of black pixels: Fault::black
  int saturated_level = 250;      // a pixel at or above this is saturated
  int saturated_permille = 900;   // at least this share of saturated pixels: Fault::saturated
  int min_texture_q4 = 8;         // mean |I(c, k + 1) - I(c, k)| below 0.5 grey level: textureless
  int max_gain_percent = 125;     // brighter mean over darker mean above 1.25: gain_mismatch
  int min_valid_permille = 20;    // valid disparities below 2 % of the matchable pixels: too_few_matches
  bool check_timestamps = true;
  bool check_frozen = true;
};

// ok, or bad_parameter when a threshold is outside its range.
constexpr Status check_frame_params(const FrameCheckParams& p) noexcept {
  if (p.black_level < 0 || p.black_level > 254 || p.saturated_level < 1 || p.saturated_level > 255 ||
      p.black_level >= p.saturated_level)
    return Status::bad_parameter;
  if (p.black_permille < 1 || p.black_permille > 1000 || p.saturated_permille < 1 || p.saturated_permille > 1000)
    return Status::bad_parameter;
  if (p.min_texture_q4 < 0 || p.min_texture_q4 > 255 * 16) return Status::bad_parameter;
  if (p.max_gain_percent < 100 || p.max_gain_percent > 10000) return Status::bad_parameter;
  if (p.min_valid_permille < 0 || p.min_valid_permille > 1000) return Status::bad_parameter;
  return Status::ok;
}

// One pass of statistics over a grey image.
struct ImageStats {
  std::int64_t pixels = 0;
  std::uint64_t sum = 0;          // of the grey levels
  std::int64_t black = 0;         // pixels at or below the black level
  std::int64_t saturated = 0;     // pixels at or above the saturation level
  std::uint64_t texture_sum = 0;  // sum of |I(c, k + 1) - I(c, k)| over the image
  std::int64_t texture_steps = 0; // (height - 1) x width
  std::uint32_t hash = 0;         // FNV-1a over the pixels, row by row (padding excluded)

  // Mean grey level, in 1/16 (0 for an empty image).
  constexpr std::int64_t mean_q4() const noexcept {
    return pixels > 0 ? static_cast<std::int64_t>(sum * 16u / static_cast<std::uint64_t>(pixels)) : 0;
  }
  // Mean absolute step along the rows, in 1/16 grey level (0 with one row).
  constexpr std::int64_t texture_q4() const noexcept {
    return texture_steps > 0
               ? static_cast<std::int64_t>(texture_sum * 16u / static_cast<std::uint64_t>(texture_steps))
               : 0;
  }
};

constexpr std::uint32_t fnv1a_offset = 2166136261u;
constexpr std::uint32_t fnv1a_prime = 16777619u;

// The statistics of `img`; ok, or the view's Status (nothing is written).
inline Status image_stats(ImageView<const std::uint8_t> img, int black_level, int saturated_level,
                          ImageStats& out) noexcept {
  if (Status s = check_view(img); s != Status::ok) return s;
  ImageStats st;
  st.hash = fnv1a_offset;
  const unsigned black = black_level < 0 ? 0u : static_cast<unsigned>(black_level);
  const unsigned sat = saturated_level < 0 ? 0u : static_cast<unsigned>(saturated_level);
  const std::uint8_t* prev = nullptr;
  for (int k = 0; k < img.height; ++k) {
    const std::uint8_t* row = img.row(k);
    std::uint32_t row_sum = 0, row_texture = 0;  // at most 4096 x 255 per row: no overflow below 2^24 columns
    for (int c = 0; c < img.width; ++c) {
      const unsigned v = row[c];
      row_sum += v;
      st.black += v <= black ? 1 : 0;
      st.saturated += (sat > 0 && v >= sat) ? 1 : 0;
      st.hash = (st.hash ^ v) * fnv1a_prime;
      if (prev) {
        const unsigned p = prev[c];
        row_texture += v > p ? v - p : p - v;
      }
    }
    st.sum += row_sum;
    st.texture_sum += row_texture;
    prev = row;
  }
  st.pixels = static_cast<std::int64_t>(img.width) * img.height;
  st.texture_steps = static_cast<std::int64_t>(img.width) * (img.height - 1);
  out = st;
  return Status::ok;
}

// What the checks found. fault == none: the frame (so far) gives a measurement.
struct FrameHealth {
  Fault fault = Fault::none;
  FaultCamera camera = FaultCamera::none;
  Status status = Status::ok;  // pipeline_error: the failing stage's Status
  bool images_checked = false;     // front and rear below hold the remapped images' statistics
  ImageStats front{}, rear{};
  bool disparity_checked = false;  // valid_px and matchable_px below are the map's
  std::int32_t valid_px = 0;       // disparities >= 0
  std::int32_t matchable_px = 0;   // not marked border (-1)

  constexpr bool ok() const noexcept { return fault == Fault::none; }
};

class FrameCheck {
 public:
  // bad_parameter (and the previous parameters kept) when a threshold is out of range.
  Status configure(const FrameCheckParams& p) noexcept {
    if (Status s = check_frame_params(p); s != Status::ok) return s;
    p_ = p;
    reset();
    return Status::ok;
  }
  const FrameCheckParams& params() const noexcept { return p_; }

  // Forgets the previous frames (after a restart of the cameras).
  void reset() noexcept {
    for (int i = 0; i < 2; ++i) {
      have_ts_[i] = have_hash_[i] = false;
      ts_[i] = 0;
      hash_[i] = 0;
    }
  }

  // Step 1: starts a new verdict in `h` (every field reset).
  Fault check_arrival(const FramePair& pair, FrameHealth& h) noexcept {
    h = FrameHealth{};
    const bool f = pair.front.data != nullptr, r = pair.rear.data != nullptr;
    FaultCamera back = FaultCamera::none, repeat = FaultCamera::none;
    if (p_.check_timestamps && pair.has_timestamps) {
      const std::int64_t t[2] = {pair.front_timestamp_ns, pair.rear_timestamp_ns};
      const bool here[2] = {f, r};
      const FaultCamera cam[2] = {FaultCamera::front, FaultCamera::rear};
      for (int i = 0; i < 2; ++i) {
        if (!here[i]) continue;
        if (have_ts_[i] && t[i] < ts_[i]) back = back | cam[i];
        if (have_ts_[i] && t[i] == ts_[i]) repeat = repeat | cam[i];
        ts_[i] = t[i];
        have_ts_[i] = true;
      }
    }
    if (!f && !r) return set(h, Fault::no_frame, FaultCamera::both);
    if (!f || !r) return set(h, Fault::missing, f ? FaultCamera::rear : FaultCamera::front);
    if (back != FaultCamera::none) return set(h, Fault::timestamp_backwards, back);
    if (repeat != FaultCamera::none) return set(h, Fault::timestamp_repeated, repeat);
    return Fault::none;
  }

  // Step 2, on the remapped front and rear images (the same size). A view
  // error is Fault::pipeline_error with its Status in h.status.
  Fault check_images(ImageView<const std::uint8_t> front, ImageView<const std::uint8_t> rear,
                     FrameHealth& h) noexcept {
    Status s = image_stats(front, p_.black_level, p_.saturated_level, h.front);
    if (s == Status::ok) s = image_stats(rear, p_.black_level, p_.saturated_level, h.rear);
    if (s == Status::ok && !front.same_size(rear)) s = Status::size_mismatch;
    if (s != Status::ok) {
      h.status = s;
      return set(h, Fault::pipeline_error, FaultCamera::none);
    }
    h.images_checked = true;
    const ImageStats* st[2] = {&h.front, &h.rear};
    FaultCamera black = FaultCamera::none, sat = FaultCamera::none, flat = FaultCamera::none,
                frozen = FaultCamera::none;
    const FaultCamera cam[2] = {FaultCamera::front, FaultCamera::rear};
    for (int i = 0; i < 2; ++i) {
      const ImageStats& x = *st[i];
      if (x.black * 1000 >= static_cast<std::int64_t>(p_.black_permille) * x.pixels) black = black | cam[i];
      if (x.saturated * 1000 >= static_cast<std::int64_t>(p_.saturated_permille) * x.pixels) sat = sat | cam[i];
      if (x.texture_q4() < p_.min_texture_q4) flat = flat | cam[i];
      if (p_.check_frozen && have_hash_[i] && x.hash == hash_[i]) frozen = frozen | cam[i];
      hash_[i] = x.hash;
      have_hash_[i] = true;
    }
    if (black != FaultCamera::none) return set(h, Fault::black, black);
    if (sat != FaultCamera::none) return set(h, Fault::saturated, sat);
    if (flat != FaultCamera::none) return set(h, Fault::textureless, flat);
    if (frozen != FaultCamera::none) return set(h, Fault::frozen, frozen);
    // Brighter over darker, against max_gain_percent (same pixel counts, so the sums compare).
    const std::uint64_t sf = h.front.sum, sr = h.rear.sum;
    const std::uint64_t hi = sf > sr ? sf : sr, lo = sf > sr ? sr : sf;
    if (hi * 100u > lo * static_cast<std::uint64_t>(p_.max_gain_percent))
      return set(h, Fault::gain_mismatch, sf > sr ? FaultCamera::front : FaultCamera::rear);
    return Fault::none;
  }

  // Step 3, on the disparity map.
  Fault check_disparity(ImageView<const disparity_q4> disp, FrameHealth& h) noexcept {
    if (Status s = check_view(disp); s != Status::ok) {
      h.status = s;
      return set(h, Fault::pipeline_error, FaultCamera::none);
    }
    std::int32_t valid = 0, matchable = 0;
    for (int k = 0; k < disp.height; ++k) {
      const disparity_q4* row = disp.row(k);
      for (int c = 0; c < disp.width; ++c) {
        valid += row[c] >= 0 ? 1 : 0;
        matchable += row[c] != disparity_border ? 1 : 0;
      }
    }
    h.disparity_checked = true;
    h.valid_px = valid;
    h.matchable_px = matchable;
    if (matchable == 0 || static_cast<std::int64_t>(valid) * 1000 <
                              static_cast<std::int64_t>(p_.min_valid_permille) * matchable)
      return set(h, Fault::too_few_matches, FaultCamera::none);
    return Fault::none;
  }

 private:
  static Fault set(FrameHealth& h, Fault f, FaultCamera c) noexcept {
    h.fault = f;
    h.camera = c;
    return f;
  }

  FrameCheckParams p_{};
  std::int64_t ts_[2] = {0, 0};
  std::uint32_t hash_[2] = {0, 0};
  bool have_ts_[2] = {false, false};
  bool have_hash_[2] = {false, false};
};

}  // namespace beeline
