// The matcher's frame for an image pair (desktop only): what `beeline match`
// does to LEFT/RIGHT before the matcher runs, and back.
//
//  - Prefilter (optional) in the images' own frame: scharr_u8 with the
//    derivative along the matching axis (Axis::y: along rows k; Axis::x:
//    along x), shift scharr_default_shift unless the caller picks another
//    (a negative shift: no prefilter, raw intensities).
//  - Axis::y: the images are the matcher's front and rear as they are.
//  - Axis::x (Middlebury/KITTI: left x matches right x - d): transpose and
//    mirror, T(c, k) = I(W - 1 - k, c), so that column x becomes row
//    k = W - 1 - x and the match x - d becomes row k + d (geometry.md's
//    coaxial convention), with left = front and right = rear. The matcher
//    then sees an image H wide and W high.
//
// to_image_frame() maps the matcher's Q4 output back to the LEFT (front)
// frame as float px, NaN where invalid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/filter/scharr.hpp"

namespace beeline::io {

// T(c, k) = I(W - 1 - k, c) for an image I of w x h: the result is h wide, w high.
inline std::vector<std::uint8_t> transpose_mirror(ImageView<const std::uint8_t> in) {
  const auto w = static_cast<std::size_t>(in.width);
  const auto h = static_cast<std::size_t>(in.height);
  std::vector<std::uint8_t> out(w * h);
  for (std::size_t k = 0; k < w; ++k) {
    for (std::size_t c = 0; c < h; ++c) out[k * h + c] = in.row(static_cast<int>(c))[w - 1 - k];
  }
  return out;
}

// The matcher's input: front and rear, width x height, stride = width.
struct MatchingPair {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> front, rear;
  ImageView<const std::uint8_t> front_view() const noexcept { return {front.data(), width, height}; }
  ImageView<const std::uint8_t> rear_view() const noexcept { return {rear.data(), width, height}; }
};

inline Status prepare_pair(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right, Axis axis,
                           int prefilter_shift, MatchingPair& out) {
  if (Status s = check_view(left); s != Status::ok) return s;
  if (Status s = check_view(right); s != Status::ok) return s;
  if (!left.same_size(right)) return Status::size_mismatch;
  const int w = left.width;
  const int h = left.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<std::uint8_t> f(n), r(n);
  if (prefilter_shift >= 0) {
    Status s = scharr_u8(left, {f.data(), w, h}, axis, prefilter_shift);
    if (s == Status::ok) s = scharr_u8(right, {r.data(), w, h}, axis, prefilter_shift);
    if (s != Status::ok) return s;
  } else {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
        f[i] = left(x, y);
        r[i] = right(x, y);
      }
    }
  }
  if (axis == Axis::x) {
    out.front = transpose_mirror({f.data(), w, h});
    out.rear = transpose_mirror({r.data(), w, h});
    out.width = h;
    out.height = w;
  } else {
    out.front.swap(f);
    out.rear.swap(r);
    out.width = w;
    out.height = h;
  }
  return Status::ok;
}

// The matcher's output (in its frame) as float px in the LEFT/front image
// frame of w x h, NaN where invalid.
inline std::vector<float> to_image_frame(ImageView<const disparity_q4> disp, Axis axis, int w, int h) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> out(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), nan);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const disparity_q4 d = axis == Axis::y ? disp(x, y) : disp(y, w - 1 - x);
      out[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] =
          disparity_valid(d) ? disparity_to_px(d) : nan;
    }
  }
  return out;
}

}  // namespace beeline::io
