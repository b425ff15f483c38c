// Runs every kernel with the global allocation functions replaced by
// counting ones, in a build without exceptions and RTTI. Any allocation
// while the kernels run fails the test. The counter is itself checked first,
// so that a hook that does not fire cannot pass the test.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "beeline/beeline.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/plane_fit_3d.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/health/estimate.hpp"
#include "beeline/health/frame_check.hpp"
#include "beeline/health/imu_check.hpp"
#include "beeline/geometry/rays_generate.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void __libc_free(void*);

namespace {
volatile bool armed = false;
volatile unsigned long allocations = 0;
void note() {
  if (armed) allocations = allocations + 1;
}
}  // namespace

extern "C" void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }
void* operator new(std::size_t n) {
  note();
  void* p = __libc_malloc(n ? n : 1);
  if (!p) std::abort();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return operator new(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }

namespace {

constexpr int W = 200, H = 288, RW = 1280, RH = 960;
std::uint8_t raw[RH][RW];
beeline::RemapTableStorage<W, H, 400000> table;
std::uint8_t front[H][W], rear[H][W], front_g[H][W], rear_g[H][W];
std::int16_t grad[H][W];
beeline::disparity_q4 disp[H][W];
beeline::SadMatcher<W, 16> matcher;
beeline::RayTable<W, H> rays;

int fail(const char* what) {
  std::printf("FAIL: %s\n", what);
  return 1;
}

}  // namespace

int main() {
  // The hook must see both malloc and operator new, or this test proves nothing.
  armed = true;
  void* volatile probe = std::malloc(16);
  int* volatile probe2 = new int(3);
  armed = false;
  std::free(probe);
  delete probe2;
  if (allocations != 2) return fail("the allocation counter does not see malloc and new");
  allocations = 0;

  unsigned s = 1;
  for (int k = 0; k < H; ++k)
    for (int c = 0; c < W; ++c) front[k][c] = static_cast<std::uint8_t>((s = s * 1664525u + 1013904223u) >> 24);
  for (int k = 0; k < H; ++k)
    for (int c = 0; c < W; ++c) rear[k][c] = front[k >= 4 ? k - 4 : 0][c];

  for (int y = 0; y < RH; ++y)
    for (int x = 0; x < RW; ++x) raw[y][x] = static_cast<std::uint8_t>((x * 7 + y * 13) ^ (x * y));

  armed = true;
  // Table generation (start-up) and the remap kernel.
  beeline::RemapCamera cam;
  cam.model = beeline::KannalaBrandt<double>::from_opencv_fisheye(300, 300, 639.5, 479.5, -0.01, 0.045, -0.043, 0.008);
  cam.raw_width = RW;
  cam.raw_height = RH;
  cam.R_body_cam = beeline::mounting_upright();
  if (beeline::generate_remap_table(cam, beeline::RemapParams{}, table) != beeline::Status::ok) return fail("table");
  if (beeline::remap(table.view(), {&raw[0][0], RW, RH}, {&front[0][0], W, H}) != beeline::Status::ok)
    return fail("remap");
  double u = 0, v = 0, x = 0, y = 0, z = 0;
  if (!cam.model.project(0.3, 0.2, 1.0, u, v) || !cam.model.unproject(u, v, x, y, z)) return fail("camera");
  const beeline::ImageView<const std::uint8_t> f(&front[0][0], W, H), b(&rear[0][0], W, H);
  if (beeline::scharr(f, {&grad[0][0], W, H}) != beeline::Status::ok) return fail("scharr");
  if (beeline::scharr_u8(f, {&front_g[0][0], W, H}) != beeline::Status::ok) return fail("scharr_u8");
  if (beeline::scharr_u8(b, {&rear_g[0][0], W, H}) != beeline::Status::ok) return fail("scharr_u8");
  beeline::MatchParams p;
  p.uniqueness_percent = 10;
  p.texture_threshold = 100;
  if (matcher.configure(p, W, H) != beeline::Status::ok) return fail("configure");
  if (matcher.match({&front_g[0][0], W, H}, {&rear_g[0][0], W, H}, {&disp[0][0], W, H}) != beeline::Status::ok)
    return fail("match");
  // Failing calls must not allocate either (no error strings built on the heap).
  if (matcher.match({nullptr, W, H}, b, {&disp[0][0], W, H}) == beeline::Status::ok) return fail("null accepted");
  const char* msg = beeline::to_string(beeline::Status::bad_window);
  // Geometry: ray table (start-up), accumulation + closed-form solve, RANSAC with IRLS, 3D fit, clearance.
  const beeline::ImageView<const beeline::disparity_q4> dv(&disp[0][0], W, H);
  beeline::Ranging<float> rng;
  beeline::PlaneEstimate<float> fit;
  beeline::RansacParams rp;
  rp.irls_iterations = 2;
  beeline::RansacResult<double> rr;
  beeline::Clearance<float> cyl;
  if (beeline::generate_ray_table(beeline::RayParams{}, rays) != beeline::Status::ok ||
      beeline::make_ranging(0.2f, H, 3.5f, rng) != beeline::Status::ok)
    return fail("rays");
  (void)beeline::fit_plane_guarded(dv, rays, rng.k_m_px, beeline::PlaneFitParams{}, fit);
  (void)beeline::fit_plane_ransac(dv, rays, static_cast<double>(rng.k_m_px), rp, rr);
  (void)beeline::fit_plane_3d(dv, rays, rng, fit);
  (void)beeline::cylinder_clearance(dv, rng, cyl);
  // The health checks: arrival and timestamps, image statistics and repeats, the disparity share, the estimate, the IMU.
  beeline::FrameCheck check;
  beeline::FrameHealth health;
  if (check.configure(beeline::FrameCheckParams{}) != beeline::Status::ok) return fail("frame check");
  const beeline::FramePair pair{f, b, true, 1000, 1000};
  (void)check.check_arrival(pair, health);
  (void)check.check_images(f, b, health);
  (void)check.check_images(f, b, health);  // frozen
  (void)check.check_disparity(dv, health);
  const beeline::StateEstimate<double> est = beeline::make_estimate(health, beeline::Status::ok, rr, 1000);
  beeline::ImuMeasurement<float> imu;
  imu.gyro_rad_s[0] = 1e9f;
  const char* fault = beeline::to_string(beeline::check_imu(imu));
  armed = false;
  if (est.fault != beeline::Fault::frozen) return fail("the frozen frame was not seen");

  std::printf("kernels ran with %lu allocations (%s, %s)\n", allocations, msg, fault);
  return allocations == 0 ? 0 : 1;
}
