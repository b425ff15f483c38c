// The firmware's work, shared by the Cortex-M image (main_mcu.cpp) and its
// host twin (main_host.cpp), which must print the same bytes for the same
// frames: one frame is remap -> Scharr -> bidirectional SAD -> guarded plane
// fit and collision-free cylinder -> the flight controller's cascade.
//
// The tables come from the header `beeline tables` wrote (BEELINE_FW_TABLES,
// namespace BEELINE_FW_NS): constexpr arrays, so they stay in flash.
//
// Memory layout (BEELINE_FW_LAYOUT):
//   stream   (default): the remapped images are never held whole. Each
//            remapped row is produced into a 3-row ring and Scharr's output
//            row is computed from the ring as soon as its row below exists;
//            only the two gradient images, the disparity map and the matcher
//            are full-size. Bit-identical to the whole-image stages (remap of
//            a one-row table slice is the table's row; scharr_row_u8 with the
//            reflect-101 neighbours is scharr_u8's row).
//   pipeline: beeline::Pipeline<PipelineConfig<W, H, D>> (pipeline.hpp), five
//            full images plus the matcher, for comparison.
//
// Every buffer is static; nothing here allocates, throws or uses double.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include BEELINE_FW_TABLES
#include "beeline/control/flight_control.hpp"
#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/filter/scharr.hpp"
#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/remap/table.hpp"
#include "beeline/stereo/sad.hpp"
#if BEELINE_FW_LAYOUT_PIPELINE
#include "beeline/pipeline.hpp"
#endif

namespace beeline_fw {

namespace tables = BEELINE_FW_NS;
constexpr int raw_w = tables::raw_width;
constexpr int raw_h = tables::raw_height;
constexpr int W = tables::width;
constexpr int H = tables::height;
constexpr int D = tables::num_disparities;
constexpr std::size_t raw_bytes = static_cast<std::size_t>(raw_w) * static_cast<std::size_t>(raw_h);
// Control steps per camera frame: 100 Hz loops, 15 Hz camera (rounded up).
constexpr int control_steps_per_frame = 7;
constexpr float control_period_s = 0.01f;

// The raw frames are the camera driver's (DMA) buffers on a real board; here
// the loader fills them. Kept apart from the working memory in a section of
// their own (the linker script's .frames) so the size report separates them.
#if defined(__arm__)
#define BEELINE_FW_FRAMES_SECTION __attribute__((section(".frames")))
#else
#define BEELINE_FW_FRAMES_SECTION
#endif

// CRC-32 (IEEE 802.3, reflected), a nibble at a time (a 64-byte table).
inline std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t n) noexcept {
  static constexpr std::uint32_t nibble[16] = {
      0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
      0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    crc = (crc >> 4) ^ nibble[crc & 0xFu];
    crc = (crc >> 4) ^ nibble[crc & 0xFu];
  }
  return ~crc;
}

inline std::uint32_t bits(float f) noexcept {
  std::uint32_t u = 0;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

// A line of text built without printf (no heap, no float formatting code):
// decimal integers and hexadecimal words only.
class Line {
 public:
  Line& str(const char* s) noexcept {
    while (*s != '\0' && n_ < sizeof(buf_) - 1) buf_[n_++] = *s++;
    buf_[n_] = '\0';
    return *this;
  }
  Line& dec(long v) noexcept {
    char tmp[24];
    int k = 0;
    unsigned long u = v < 0 ? 0ul - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
    do {
      tmp[k++] = static_cast<char>('0' + u % 10u);
      u /= 10u;
    } while (u != 0u);
    if (v < 0) tmp[k++] = '-';
    char out[24];
    for (int i = 0; i < k; ++i) out[i] = tmp[k - 1 - i];
    out[k] = '\0';
    return str(out);
  }
  Line& hex(std::uint32_t v) noexcept {
    char out[11] = {'0', 'x'};
    for (int i = 0; i < 8; ++i) out[2 + i] = "0123456789abcdef"[(v >> (28 - 4 * i)) & 0xFu];
    out[10] = '\0';
    return str(out);
  }
  // A float as its bit pattern and, for reading, milli-units rounded (the
  // rounding is the same float arithmetic on both sides).
  Line& flt(const char* name, float v) noexcept {
    str(" ").str(name).str(" ").hex(bits(v));
    if (v == v && v < 2.0e9f && v > -2.0e9f) str(" (").dec(static_cast<long>(v * 1000.0f)).str("e-3)");
    return *this;
  }
  const char* c_str() const noexcept { return buf_; }
  std::size_t size() const noexcept { return n_; }
  void clear() noexcept { n_ = 0, buf_[0] = '\0'; }

 private:
  char buf_[640] = {};
  std::size_t n_ = 0;
};

// ---- the working memory, all static
// The matcher's backend: on the Cortex-M the DSP extension's with the ring of
// cost planes, 65 KB more than the default's fold at the reference size, for
// a third fewer instructions per frame (README, Instructions per frame).
#if BEELINE_HAVE_DSP_BACKEND && BEELINE_TARGET_DSP
using MatcherBackend = beeline::sad_backend::DspCostRing;
#else
using MatcherBackend = beeline::sad_backend::Default;
#endif
#if BEELINE_FW_LAYOUT_PIPELINE
using PipelineT = beeline::Pipeline<beeline::PipelineConfig<W, H, D, MatcherBackend>>;
inline PipelineT pipeline;
#else
// Plain arrays, not FixedImage: an object with a nonzero member (FixedImage's
// size) is placed in .data, whose initial image would cost flash too.
inline std::uint8_t front_g[H][W], rear_g[H][W];
inline beeline::disparity_q4 disparity[H][W];
inline beeline::SadMatcher<W, D, MatcherBackend> matcher;
inline std::uint8_t ring[2][3][W];  // remapped rows k - 1, k, k + 1 of each camera
#endif
inline beeline::FlightController<float> controller;
inline beeline::Ranging<float> ranging;
inline bool engaged = false;

struct FrameResult {
  beeline::Status status = beeline::Status::ok;        // of the vision stages
  beeline::Status fit_status = beeline::Status::ok;
  std::uint32_t disparity_crc = 0;
  std::int32_t valid = 0;
  beeline::PlaneEstimate<float> plane{};
  beeline::Clearance<float> cylinder{};
  beeline::ControlOutputs<float> command{};
  std::uint32_t command_crc = 0;  // every control step's aileron and elevator bits
};

inline beeline::MatchParams match_params() noexcept {
  beeline::MatchParams p;
  p.window = tables::window;
  p.num_disparities = tables::num_disparities;
  return p;
}

// Once at start-up: the tables are checked (they are in flash, generated
// elsewhere), the matcher and the controller configured.
inline beeline::Status configure() noexcept {
  using beeline::Status;
  if (Status s = beeline::validate_remap_table(tables::front_table()); s != Status::ok) return s;
  if (Status s = beeline::validate_remap_table(tables::rear_table()); s != Status::ok) return s;
  if (Status s = beeline::check_ray_table(tables::ray_table); s != Status::ok) return s;
  if (Status s = beeline::make_ranging(tables::baseline_m, H, tables::r_max, ranging); s != Status::ok) return s;
#if BEELINE_FW_LAYOUT_PIPELINE
  if (Status s = pipeline.configure(tables::front_table(), tables::rear_table(), match_params()); s != Status::ok)
    return s;
#else
  if (Status s = matcher.configure(match_params(), W, H); s != Status::ok) return s;
#endif
  beeline::FlightControlConfig<float> c;
  c.control_period_s = control_period_s;
  return controller.configure(c);
}

#if !BEELINE_FW_LAYOUT_PIPELINE
// One remapped row k of a camera, from the table's row k alone: the table
// view of that single row (its codes, its two row starts; taps indexed as in
// the whole table) into a one-row output.
inline beeline::Status remap_one_row(const beeline::RemapTableView& t, beeline::ImageView<const std::uint8_t> raw, int k,
                                     std::uint8_t* out) noexcept {
  const beeline::RemapTableView row{t.raw_width, t.raw_height, t.width, 1,
                                    t.pixel_code + static_cast<std::ptrdiff_t>(k) * t.width, t.row_start + k, t.taps};
  return beeline::remap_rows(row, raw, beeline::ImageView<std::uint8_t>(out, t.width, 1), 0, 1);
}

// Remap and Scharr of one camera through its 3-row ring.
inline beeline::Status remap_scharr_streamed(const beeline::RemapTableView& t, beeline::ImageView<const std::uint8_t> raw,
                                             std::uint8_t (&rows)[3][W], beeline::ImageView<std::uint8_t> grad) noexcept {
  using beeline::Status;
  for (int k = 0; k < 2 && k < H; ++k)
    if (Status s = remap_one_row(t, raw, k, rows[k % 3]); s != Status::ok) return s;
  for (int y = 0; y < H; ++y) {
    if (y + 1 < H && y + 1 >= 2)
      if (Status s = remap_one_row(t, raw, y + 1, rows[(y + 1) % 3]); s != Status::ok) return s;
    const int above = beeline::detail::reflect101_prev(y, H);
    const int below = beeline::detail::reflect101_next(y, H);
    beeline::scharr_row_u8(rows[above % 3], rows[y % 3], rows[below % 3], W, beeline::Axis::y,
                           beeline::scharr_default_shift, grad.row(y));
  }
  return Status::ok;
}
#endif

// The vision stages: raw pair -> disparity map.
inline beeline::Status vision(const std::uint8_t* front_raw, const std::uint8_t* rear_raw) noexcept {
  const beeline::ImageView<const std::uint8_t> f(front_raw, raw_w, raw_h), r(rear_raw, raw_w, raw_h);
#if BEELINE_FW_LAYOUT_PIPELINE
  return pipeline.process(f, r);
#else
  using beeline::Status;
  const beeline::ImageView<std::uint8_t> fg(&front_g[0][0], W, H), rg(&rear_g[0][0], W, H);
  if (Status s = remap_scharr_streamed(tables::front_table(), f, ring[0], fg); s != Status::ok) return s;
  if (Status s = remap_scharr_streamed(tables::rear_table(), r, ring[1], rg); s != Status::ok) return s;
  return matcher.match(beeline::ImageView<const std::uint8_t>(fg), beeline::ImageView<const std::uint8_t>(rg),
                       beeline::ImageView<beeline::disparity_q4>(&disparity[0][0], W, H));
#endif
}

inline beeline::ImageView<const beeline::disparity_q4> disparity_map() noexcept {
#if BEELINE_FW_LAYOUT_PIPELINE
  return pipeline.disparity();
#else
  return {&disparity[0][0], W, H};
#endif
}

// How far a frame goes (the instruction count per stage runs the frame up
// to one of them; the results are compared only for `all`).
enum class Stage : int { remap = 1, match = 2, fit = 3, control = 4, all = 5 };

// One frame end to end. `index` drives the synthetic IMU rates.
inline FrameResult process_frame(const std::uint8_t* front_raw, const std::uint8_t* rear_raw, int index,
                                 Stage upto = Stage::all) noexcept {
  using beeline::Status;
  FrameResult out;
#if !BEELINE_FW_LAYOUT_PIPELINE
  if (upto == Stage::remap) {
    const beeline::ImageView<const std::uint8_t> f(front_raw, raw_w, raw_h), r(rear_raw, raw_w, raw_h);
    out.status = remap_scharr_streamed(tables::front_table(), f, ring[0], {&front_g[0][0], W, H});
    if (out.status == Status::ok)
      out.status = remap_scharr_streamed(tables::rear_table(), r, ring[1], {&rear_g[0][0], W, H});
    return out;
  }
#endif
  out.status = vision(front_raw, rear_raw);
  if (upto == Stage::match) return out;
  const beeline::ImageView<const beeline::disparity_q4> d = disparity_map();
  if (out.status == Status::ok) {
    if (upto == Stage::all) {
      std::uint32_t crc = 0;
      for (int k = 0; k < H; ++k) {
        crc = crc32(crc, d.row(k), static_cast<std::size_t>(W) * sizeof(beeline::disparity_q4));
        for (int c = 0; c < W; ++c) out.valid += d.row(k)[c] >= 0 ? 1 : 0;
      }
      out.disparity_crc = crc;
    }
    out.fit_status = beeline::fit_plane_guarded(d, tables::ray_table, ranging.k_m_px, beeline::PlaneFitParams{}, out.plane);
    (void)beeline::cylinder_clearance(d, ranging, out.cylinder);
  } else {
    out.fit_status = Status::not_configured;
  }
  if (upto == Stage::fit) return out;
  const bool vision_ok = out.status == Status::ok && out.fit_status == Status::ok;

  // The controller: one vision update, then the IMU-rate steps until the next frame.
  beeline::ControlInputs<float> in;
  in.vision_valid = vision_ok;
  in.roll_rad = out.plane.roll_rad;
  in.pitch_rad = out.plane.pitch_rad;
  in.height_m = out.plane.height_m;
  in.guidance.clearance_valid = out.cylinder.valid;
  in.guidance.cylinder_radius_m = out.cylinder.radius_m;
  const float phase = static_cast<float>(index % 16) * 0.0625f;
  in.roll_rate_rad_s = 0.05f * (phase - 0.5f);  // a slow synthetic gyro signal
  in.pitch_rate_rad_s = -0.02f * phase;
  if (!engaged && vision_ok) {
    in.vision_fresh = true;
    engaged = controller.engage(in, 0.0f, 0.0f) == Status::ok;
  }
  std::uint32_t crc = 0;
  for (int step = 0; step < control_steps_per_frame; ++step) {
    in.vision_fresh = step == 0 && vision_ok;
    in.vision_age_s = static_cast<float>(step) * control_period_s;
    out.command = controller.update(in);
    if (upto == Stage::all) {
      const std::uint32_t w[2] = {bits(out.command.aileron_rad), bits(out.command.elevator_rad)};
      crc = crc32(crc, w, sizeof w);
    }
  }
  out.command_crc = crc;
  return out;
}

// The result line of a frame: identical text on the target and the host.
inline void format_result(int index, const FrameResult& r, Line& line) noexcept {
  line.clear();
  line.str("frame ").dec(index).str(" vision ").str(beeline::to_string(r.status));
  line.str(" disparity_crc ").hex(r.disparity_crc).str(" valid ").dec(r.valid);
  line.str(" fit ").str(beeline::to_string(r.fit_status)).str(" points ").dec(r.plane.points);
  line.flt("roll_rad", r.plane.roll_rad).flt("pitch_rad", r.plane.pitch_rad).flt("height_m", r.plane.height_m);
  line.flt("residual_px", r.plane.residual_px);
  line.str(" cylinder ").dec(r.cylinder.valid ? 1 : 0).flt("radius_m", r.cylinder.radius_m);
  line.flt("aileron_rad", r.command.aileron_rad).flt("elevator_rad", r.command.elevator_rad);
  line.flt("pitch_cmd_rad", r.command.pitch_command_rad);
  line.str(" commands_crc ").hex(r.command_crc).str("\n");
}

// The frames file (written by beeline_fw_frames on the host): a 16-byte
// header "BLFR", then width, height and count as little-endian uint32, then
// `count` pairs of raw frames (front, rear), width x height bytes each.
struct FramesHeader {
  char magic[4];
  std::uint32_t width, height, count;
};
static_assert(sizeof(FramesHeader) == 16, "the frames header is 16 bytes");

}  // namespace beeline_fw
