// Image views over caller memory, and fixed-capacity images whose size is in the type.
#pragma once

#include <cstddef>
#include <cstdint>

#include "beeline/core/status.hpp"

namespace beeline {

// An image axis. For the matcher and Scharr, y (along the rows index k) is the
// coaxial matching axis: a front pixel at row k matches the rear pixel at row k + d.
enum class Axis : unsigned char { x, y };

// A 2-D view: `width` x `height` elements, rows `stride` elements apart.
// T may be const-qualified for read-only views. Views never own memory.
template <typename T>
struct ImageView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;  // in elements, not bytes

  constexpr ImageView() = default;
  constexpr ImageView(T* d, int w, int h, std::ptrdiff_t s) noexcept : data(d), width(w), height(h), stride(s) {}
  constexpr ImageView(T* d, int w, int h) noexcept : data(d), width(w), height(h), stride(w) {}

  // A view of non-const T converts to a view of const T.
  template <typename U>
  constexpr ImageView(const ImageView<U>& o) noexcept : data(o.data), width(o.width), height(o.height), stride(o.stride) {}

  constexpr T* row(int y) const noexcept { return data + static_cast<std::ptrdiff_t>(y) * stride; }
  constexpr T& operator()(int x, int y) const noexcept { return row(y)[x]; }
  constexpr bool same_size(int w, int h) const noexcept { return width == w && height == h; }
  template <typename U>
  constexpr bool same_size(const ImageView<U>& o) const noexcept { return width == o.width && height == o.height; }
};

// The checks every kernel makes on a view it is given, in the order a caller
// would want them reported.
template <typename T>
constexpr Status check_view(const ImageView<T>& v) noexcept {
  if (v.data == nullptr) return Status::null_buffer;
  if (v.width <= 0 || v.height <= 0) return Status::zero_size;
  if (v.stride < v.width) return Status::stride_too_small;
  return Status::ok;
}

// Fixed-capacity image: storage for MaxW x MaxH elements, owned by value
// (put it in static memory), with a runtime size within that capacity (the
// full capacity until resize()). Every member is zero when default-built (the
// size is kept as its shortfall from the capacity), so a static image goes
// to .bss: a nonzero member would put the whole object, pixels included, in
// .data, whose initial image firmware also carries in flash.
template <typename T, int MaxW, int MaxH>
class FixedImage {
  static_assert(MaxW > 0 && MaxH > 0, "capacity must be positive");

 public:
  static constexpr int max_width = MaxW;
  static constexpr int max_height = MaxH;

  constexpr FixedImage() = default;

  // Sets the runtime size; the stride stays MaxW.
  constexpr Status resize(int w, int h) noexcept {
    if (w <= 0 || h <= 0) return Status::zero_size;
    if (w > MaxW || h > MaxH) return Status::too_large;
    width_short_ = MaxW - w;
    height_short_ = MaxH - h;
    return Status::ok;
  }
  constexpr ImageView<T> view() noexcept { return {pixels_, width(), height(), MaxW}; }
  constexpr ImageView<const T> view() const noexcept { return {pixels_, width(), height(), MaxW}; }
  constexpr int width() const noexcept { return MaxW - width_short_; }
  constexpr int height() const noexcept { return MaxH - height_short_; }

 private:
  T pixels_[static_cast<std::size_t>(MaxW) * static_cast<std::size_t>(MaxH)] = {};
  int width_short_ = 0;  // MaxW - width
  int height_short_ = 0;
};

}  // namespace beeline
