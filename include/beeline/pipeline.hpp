// One frame, end to end, with static buffers: raw front and rear frames ->
// remap -> Scharr -> bidirectional SAD. The pipeline owns every buffer (put
// the object in static memory) and calls the stages in order; each stage is
// the same function a caller could use alone. process(FramePair, FrameCheck&,
// FrameHealth&) runs the same stages with the frame checks of
// health/frame_check.hpp around them.
#pragma once

#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/filter/scharr.hpp"
#include "beeline/health/frame_check.hpp"
#include "beeline/remap/packed_table.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/remap/table.hpp"
#include "beeline/stereo/sad.hpp"

namespace beeline {

// The flight configuration's sizes, in the type: buffers are arrays and loops
// have known bounds. A runtime MatchParams within these maxima is checked once,
// in configure(). MatcherBackend is the SAD matcher's (stereo/sad.hpp): the
// build's default, or one chosen for its memory (sad_backend::DspCostRing).
template <int Width, int Height, int MaxDisparities, typename MatcherBackend = sad_backend::Default>
struct PipelineConfig {
  static constexpr int width = Width;
  static constexpr int height = Height;
  static constexpr int max_disparities = MaxDisparities;
  using matcher_backend = MatcherBackend;
};

// The chapter's Table 1: 200 x 288 remapped, disparities up to 16.
using ReferenceConfig = PipelineConfig<200, 288, 16>;

template <class Config>
class Pipeline {
 public:
  static constexpr int width = Config::width;
  static constexpr int height = Config::height;
  using Matcher = SadMatcher<width, Config::max_disparities, typename Config::matcher_backend>;

  // The tables stay the caller's (flash or a generated table's storage) and
  // must outlive the pipeline's use of them. Both must map to width x height.
  Status configure(const RemapTableView& front_table, const RemapTableView& rear_table, const MatchParams& match,
                   int prefilter_shift = scharr_default_shift) noexcept {
    configured_ = false;
    if (Status s = check_setup(front_table, rear_table, match, prefilter_shift); s != Status::ok) return s;
    front_table_ = front_table;
    rear_table_ = rear_table;
    packed_ = false;
    prefilter_shift_ = prefilter_shift;
    configured_ = true;
    return Status::ok;
  }

  // The same with packed tables (remap/packed_table.hpp): the same images,
  // fewer instructions on the SIMD hosts; the raw frames must then have the
  // stride the tables were packed for (else table_mismatch per frame). The
  // tables stay the caller's, like the others.
  Status configure(const PackedRemapTableView& front_table, const PackedRemapTableView& rear_table,
                   const MatchParams& match, int prefilter_shift = scharr_default_shift) noexcept {
    configured_ = false;
    if (Status s = check_setup(front_table, rear_table, match, prefilter_shift); s != Status::ok) return s;
    front_packed_ = front_table;
    rear_packed_ = rear_table;
    packed_ = true;
    prefilter_shift_ = prefilter_shift;
    configured_ = true;
    return Status::ok;
  }

  // Runs one frame. On an error the outputs are not to be used.
  Status process(ImageView<const std::uint8_t> front_raw, ImageView<const std::uint8_t> rear_raw) noexcept {
    if (!configured_) return Status::not_configured;
    Status s = remap_pair(front_raw, rear_raw);
    if (s == Status::ok) s = scharr_u8(front_.view(), front_g_.view(), Axis::y, prefilter_shift_);
    if (s == Status::ok) s = scharr_u8(rear_.view(), rear_g_.view(), Axis::y, prefilter_shift_);
    if (s == Status::ok) s = matcher_.match(front_g_.view(), rear_g_.view(), disparity_.view());
    return s;
  }

  // One frame with its checks (health/frame_check.hpp), in this order:
  // arrival and timestamps (on a fault nothing is processed), the remap and
  // the remapped pair's levels, texture, repeats and gain (on a fault Scharr
  // and SAD are skipped), the matcher and the share of valid disparities.
  // health.ok(): the disparity map is a measurement of this frame. Whenever
  // the matcher did not run, the disparity map is set to disparity_border,
  // so it never holds an earlier frame's values. Returns ok when the stages
  // ran as asked (a bad frame is a Fault, not an error); a stage's error
  // Status is returned and is also health's Fault::pipeline_error.
  Status process(const FramePair& pair, FrameCheck& check, FrameHealth& health) noexcept {
    if (!configured_) {
      health = FrameHealth{};
      return fail(health, Status::not_configured);
    }
    if (check.check_arrival(pair, health) != Fault::none) return skipped();
    Status s = remap_pair(pair.front, pair.rear);
    if (s != Status::ok) return fail(health, s);
    if (check.check_images(front_.view(), rear_.view(), health) != Fault::none) return skipped();
    s = scharr_u8(front_.view(), front_g_.view(), Axis::y, prefilter_shift_);
    if (s == Status::ok) s = scharr_u8(rear_.view(), rear_g_.view(), Axis::y, prefilter_shift_);
    if (s == Status::ok) s = matcher_.match(front_g_.view(), rear_g_.view(), disparity_.view());
    if (s != Status::ok) return fail(health, s);
    check.check_disparity(disparity_.view(), health);
    return Status::ok;
  }

  ImageView<const std::uint8_t> remapped_front() const noexcept { return front_.view(); }
  ImageView<const std::uint8_t> remapped_rear() const noexcept { return rear_.view(); }
  ImageView<const disparity_q4> disparity() const noexcept { return disparity_.view(); }

 private:
  static Status validate(const RemapTableView& t) noexcept { return validate_remap_table(t); }
  static Status validate(const PackedRemapTableView& t) noexcept { return validate_packed_remap_table(t); }
  // What both configure()s check, in order: sizes, tables, prefilter, matcher.
  template <class TableView>
  Status check_setup(const TableView& front_table, const TableView& rear_table, const MatchParams& match,
                     int prefilter_shift) noexcept {
    if (front_table.width != width || front_table.height != height || rear_table.width != width ||
        rear_table.height != height)
      return Status::table_mismatch;
    if (Status s = validate(front_table); s != Status::ok) return s;
    if (Status s = validate(rear_table); s != Status::ok) return s;
    if (!scharr_shift_valid(prefilter_shift)) return Status::bad_parameter;
    return matcher_.configure(match, width, height);
  }
  Status remap_pair(ImageView<const std::uint8_t> front_raw, ImageView<const std::uint8_t> rear_raw) noexcept {
    Status s = packed_ ? remap_packed(front_packed_, front_raw, front_.view()) : remap(front_table_, front_raw, front_.view());
    if (s == Status::ok)
      s = packed_ ? remap_packed(rear_packed_, rear_raw, rear_.view()) : remap(rear_table_, rear_raw, rear_.view());
    return s;
  }
  Status skipped() noexcept {
    const ImageView<disparity_q4> d = disparity_.view();
    for (int k = 0; k < d.height; ++k)
      for (int c = 0; c < d.width; ++c) d(c, k) = disparity_border;
    return Status::ok;
  }
  Status fail(FrameHealth& health, Status s) noexcept {
    skipped();
    health.fault = Fault::pipeline_error;
    health.camera = FaultCamera::none;
    health.status = s;
    return s;
  }

  RemapTableView front_table_{};
  RemapTableView rear_table_{};
  PackedRemapTableView front_packed_{};
  PackedRemapTableView rear_packed_{};
  bool packed_ = false;
  // Zero until configure(), like every member here, so that a static
  // Pipeline is placed in .bss, not .data (see FixedImage).
  int prefilter_shift_ = 0;
  bool configured_ = false;
  FixedImage<std::uint8_t, width, height> front_, rear_, front_g_, rear_g_;
  FixedImage<disparity_q4, width, height> disparity_;
  Matcher matcher_;
};

}  // namespace beeline
