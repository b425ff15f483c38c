// Remap tables from arbitrary bytes: sizes, pixel codes, row spans (mostly
// consistent, sometimes corrupted), taps anywhere and weights 0..255; raw and
// output views with arbitrary strides. validate_remap_table must accept
// exactly the tables whose remap matches a double-precision reference, and
// remap / remap_rows must never read or write outside the arrays they are
// given, whatever the table (every array is sized exactly, so ASan sees any
// overrun). Every SIMD backend the build and CPU have (remap/remap.hpp) gives
// the scalar specification's Status and bytes, on every table, corrupt or not.
// A valid table is also packed (remap/packed_table.hpp): remap_packed gives
// the table's bytes with every backend; the packed arrays are then corrupted
// from the input (offsets, group codes, masks, weights, row starts), and
// every backend gives the scalar packed kernel's Status and bytes, reading
// nothing outside its arrays.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "beeline/remap/packed_table.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/remap/table.hpp"
#include "fuzz_util.hpp"

using beeline::RemapTap;
using beeline::Status;

namespace {

// Backend against the scalar backend on rows [b0, b1) (whole image: b0 = -2),
// each into its own copy of `out`: the same Status and the same bytes.
template <typename Backend>
void check_backend(const beeline::RemapTableView& t, const beeline::ImageView<const std::uint8_t>& rv,
                   const std::vector<std::uint8_t>& out, int w, int h, int out_stride, int b0, int b1) {
  std::vector<std::uint8_t> want = out, got = out;
  const beeline::ImageView<std::uint8_t> wv(want.data(), w, h, out_stride), gv(got.data(), w, h, out_stride);
  const Status sw = b0 == -2 ? beeline::remap<beeline::remap_backend::Scalar>(t, rv, wv)
                             : beeline::remap_rows<beeline::remap_backend::Scalar>(t, rv, wv, b0, b1);
  const Status sg = b0 == -2 ? beeline::remap<Backend>(t, rv, gv) : beeline::remap_rows<Backend>(t, rv, gv, b0, b1);
  BEELINE_FUZZ_CHECK(sg == sw);
  BEELINE_FUZZ_CHECK(got == want);
}

void check_backends(const beeline::RemapTableView& t, const beeline::ImageView<const std::uint8_t>& rv,
                    const std::vector<std::uint8_t>& out, int w, int h, int out_stride, int b0, int b1) {
#if BEELINE_HAVE_X86_BACKENDS
  check_backend<beeline::remap_backend::Sse2>(t, rv, out, w, h, out_stride, b0, b1);
  if (__builtin_cpu_supports("avx2")) check_backend<beeline::remap_backend::Avx2>(t, rv, out, w, h, out_stride, b0, b1);
#endif
#if BEELINE_HAVE_NEON_BACKEND
  check_backend<beeline::remap_backend::Neon>(t, rv, out, w, h, out_stride, b0, b1);
#endif
  (void)t, (void)rv, (void)out, (void)w, (void)h, (void)out_stride, (void)b0, (void)b1;
}

template <typename Backend>
Status packed_with(const beeline::PackedRemapTableView& p, const beeline::ImageView<const std::uint8_t>& rv,
                   std::vector<std::uint8_t>& out, int w, int h, int out_stride, int b0, int b1) {
  const beeline::ImageView<std::uint8_t> ov(out.data(), w, h, out_stride);
  return b0 == -2 ? beeline::remap_packed<Backend>(p, rv, ov) : beeline::remap_packed_rows<Backend>(p, rv, ov, b0, b1);
}

// Every backend's packed kernel against the scalar one; returns the scalar's Status.
Status check_packed_backends(const beeline::PackedRemapTableView& p, const beeline::ImageView<const std::uint8_t>& rv,
                             const std::vector<std::uint8_t>& out, std::vector<std::uint8_t>& want, int w, int h,
                             int out_stride, int b0, int b1) {
  want = out;
  const Status sw = packed_with<beeline::remap_backend::Scalar>(p, rv, want, w, h, out_stride, b0, b1);
  const auto one = [&](auto backend) {
    std::vector<std::uint8_t> got = out;
    BEELINE_FUZZ_CHECK(packed_with<decltype(backend)>(p, rv, got, w, h, out_stride, b0, b1) == sw);
    BEELINE_FUZZ_CHECK(got == want);
  };
#if BEELINE_HAVE_X86_BACKENDS
  one(beeline::remap_backend::Sse2{});
  if (__builtin_cpu_supports("avx2")) one(beeline::remap_backend::Avx2{});
#endif
#if BEELINE_HAVE_NEON_BACKEND
  one(beeline::remap_backend::Neon{});
#endif
  (void)one;
  return sw;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const int raw_w = in.ConsumeIntegralInRange(1, 40);
  const int raw_h = in.ConsumeIntegralInRange(1, 40);
  const int w = in.ConsumeIntegralInRange(1, 24);
  const int h = in.ConsumeIntegralInRange(1, 24);
  const bool corrupt_rows = in.ConsumeIntegralInRange(0, 7) == 0;

  std::vector<std::uint8_t> code(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (auto& c : code) {
    const std::uint8_t b = in.ConsumeIntegral<std::uint8_t>();
    // Mostly valid codes (0..15, a few unmapped), sometimes any byte.
    c = b < 224 ? static_cast<std::uint8_t>(b & 0x0F) : (b < 248 ? beeline::remap_unmapped : b);
  }
  std::vector<std::uint32_t> rows(static_cast<std::size_t>(h) + 1, 0);
  for (int k = 0; k < h; ++k) {
    std::uint32_t n = 0;
    for (int c = 0; c < w; ++c) n += beeline::remap_code_taps(code[static_cast<std::size_t>(k) * w + c]);
    rows[k + 1] = rows[k] + n;
  }
  if (corrupt_rows) {
    const int at = in.ConsumeIntegralInRange(0, h);
    const int delta = in.ConsumeIntegralInRange(-70, 70);
    rows[at] = static_cast<std::uint32_t>(static_cast<std::int64_t>(rows[at]) + delta);
    if (rows[h] > 64u * 24u * 24u) rows[h] = 0;  // keep the tap array small
  }
  std::vector<RemapTap> taps;
  taps.reserve(1);  // a table of unmapped pixels only still has a (non-null) tap array
  taps.resize(rows[h]);
  for (auto& t : taps) {
    t.x = static_cast<std::uint16_t>(in.ConsumeIntegralInRange(0, raw_w + 1));
    t.y = static_cast<std::uint16_t>(in.ConsumeIntegralInRange(0, raw_h + 1));
    const std::uint8_t fx = in.ConsumeIntegral<std::uint8_t>(), fy = in.ConsumeIntegral<std::uint8_t>();
    t.fx = fx <= 240 ? static_cast<std::uint8_t>(fx * 128 / 240) : fx;  // mostly 0..128, sometimes above
    t.fy = fy <= 240 ? static_cast<std::uint8_t>(fy * 128 / 240) : fy;
  }
  const int raw_stride = raw_w + in.ConsumeIntegralInRange(0, 5);
  const int out_stride = w + in.ConsumeIntegralInRange(0, 5);
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(raw_stride) * (raw_h - 1) + raw_w);
  for (auto& p : raw) p = in.ConsumeIntegral<std::uint8_t>();
  const bool extreme = in.ConsumeBool();  // all-255 raw: the accumulator's worst case
  if (extreme)
    for (auto& p : raw) p = 255;

  const beeline::RemapTableView t{raw_w, raw_h, w, h, code.data(), rows.data(), taps.data()};
  const Status valid = beeline::validate_remap_table(t);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(out_stride) * (h - 1) + w, 0xA5);
  const beeline::ImageView<const std::uint8_t> rv(raw.data(), raw_w, raw_h, raw_stride);
  const beeline::ImageView<std::uint8_t> ov(out.data(), w, h, out_stride);
  check_backends(t, rv, out, w, h, out_stride, -2, -2);
  const Status s = beeline::remap(t, rv, ov);
  if (valid == Status::ok) {
    BEELINE_FUZZ_CHECK(s == Status::ok);
    // Reference: per pixel, the mean of its taps' bilinear values, rounded half up.
    const RemapTap* tap = taps.data();
    for (int k = 0; k < h; ++k) {
      for (int c = 0; c < w; ++c) {
        const std::uint8_t cd = code[static_cast<std::size_t>(k) * w + c];
        double expect = 0;
        if (cd != beeline::remap_unmapped) {
          const int n = 1 << ((cd & 3) + ((cd >> 2) & 3));
          double sum = 0;
          for (int i = 0; i < n; ++i, ++tap) {
            const double fx = tap->fx / 128.0, fy = tap->fy / 128.0;
            const auto px = [&](int dx, int dy) { return double(raw[(tap->y + dy) * std::size_t(raw_stride) + tap->x + dx]); };
            sum += px(0, 0) * (1 - fx) * (1 - fy) + px(1, 0) * fx * (1 - fy) + px(0, 1) * (1 - fx) * fy +
                   px(1, 1) * fx * fy;
          }
          expect = std::floor(sum / n + 0.5);
        }
        BEELINE_FUZZ_CHECK(expect >= 0 && expect <= 255);
        BEELINE_FUZZ_CHECK(out[static_cast<std::size_t>(k) * out_stride + c] == expect);
      }
    }
  } else {
    BEELINE_FUZZ_CHECK(valid == Status::table_corrupt || valid == Status::too_large);
  }
  // The packed form of a valid table, in arrays of exactly its size.
  if (valid == Status::ok) {
    const std::size_t nv = beeline::remap_packed_vectors(t);
    const std::size_t groups = static_cast<std::size_t>(beeline::remap_packed_groups_per_row(w)) * h;
    std::vector<std::uint8_t> log2(groups), mask(groups);
    std::vector<std::uint32_t> prow(static_cast<std::size_t>(h) + 1), off(nv * 8);
    std::vector<std::uint16_t> wt(nv * 8);
    off.reserve(1), wt.reserve(1);  // non-null when there are no vectors
    beeline::PackedRemapTableView p;
    const Status sp = beeline::pack_remap_table(
        t, raw_stride, {log2.data(), mask.data(), groups, prow.data(), prow.size(), off.data(), wt.data(), nv}, &p);
    BEELINE_FUZZ_CHECK(sp == Status::ok);
    if (sp == Status::ok) {
      BEELINE_FUZZ_CHECK(beeline::validate_packed_remap_table(p) == Status::ok);
      std::vector<std::uint8_t> fresh(out.size(), 0xA5), want;
      BEELINE_FUZZ_CHECK(check_packed_backends(p, rv, fresh, want, w, h, out_stride, -2, -2) == Status::ok);
      BEELINE_FUZZ_CHECK(want == out);
      // Corruptions from the input, then every backend against the scalar kernel.
      for (int i = in.ConsumeIntegralInRange(0, 4); i > 0; --i) {
        switch (in.ConsumeIntegralInRange(0, 4)) {
          case 0:
            if (!off.empty()) off[in.ConsumeIntegralInRange<std::size_t>(0, off.size() - 1)] = in.ConsumeIntegral<std::uint32_t>();
            break;
          case 1: log2[in.ConsumeIntegralInRange<std::size_t>(0, groups - 1)] = in.ConsumeIntegral<std::uint8_t>(); break;
          case 2: mask[in.ConsumeIntegralInRange<std::size_t>(0, groups - 1)] = in.ConsumeIntegral<std::uint8_t>(); break;
          case 3:
            if (!wt.empty()) wt[in.ConsumeIntegralInRange<std::size_t>(0, wt.size() - 1)] = in.ConsumeIntegral<std::uint16_t>();
            break;
          default: {
            // A row start moved, within the arrays (row_start[h] is their size).
            const int at = in.ConsumeIntegralInRange(0, h - 1);
            prow[static_cast<std::size_t>(at)] = in.ConsumeIntegralInRange<std::uint32_t>(0, static_cast<std::uint32_t>(nv));
            break;
          }
        }
      }
      check_packed_backends(p, rv, fresh, want, w, h, out_stride, -2, -2);
      const int pb0 = in.ConsumeIntegralInRange(-1, h + 1), pb1 = in.ConsumeIntegralInRange(-1, h + 1);
      check_packed_backends(p, rv, fresh, want, w, h, out_stride, pb0, pb1);
    }
  }
  // A band of rows, on any table.
  const int b0 = in.ConsumeIntegralInRange(-1, h + 1);
  const int b1 = in.ConsumeIntegralInRange(-1, h + 1);
  check_backends(t, rv, out, w, h, out_stride, b0, b1);
  const Status sb = beeline::remap_rows(t, rv, ov, b0, b1);
  if (b0 < 0 || b1 < b0 || b1 > h) BEELINE_FUZZ_CHECK(sb == Status::bad_parameter);
  if (valid == Status::ok && b0 >= 0 && b0 <= b1 && b1 <= h) BEELINE_FUZZ_CHECK(sb == Status::ok);
  // Views that disagree with the table are refused.
  if (raw_w > 1) {
    const beeline::ImageView<const std::uint8_t> small(raw.data(), raw_w - 1, raw_h, raw_stride);
    BEELINE_FUZZ_CHECK(beeline::remap(t, small, ov) == Status::table_mismatch);
  }
  return 0;
}
