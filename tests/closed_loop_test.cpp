// The chapter's closed-loop protocol (section 4.2) end to end: the simulated
// trainer flown by the cascaded controller, which sees only the real
// pipeline's estimates on rendered frames (raw 480 x 360, 15 Hz, one frame
// of latency, carried to the present by a biased, noisy IMU), over the
// undulating terrain. Metrics: time to the first pass within 1 m of 10 m,
// mean unsigned error after it. Under the sanitizers (about 10x slower)
// fewer, shorter engagements fly at 320 x 240, with looser limits: they
// still prove the loop closes through the pipeline. (At 320 x 240 the
// estimate is biased near 10 m, see the README's closed-loop section.)
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "beeline/sim/closed_loop.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define BEELINE_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BEELINE_SANITIZED 1
#endif
#endif
#ifndef BEELINE_SANITIZED
#define BEELINE_SANITIZED 0
#endif

namespace {

namespace sim = beeline::sim;

TEST(ClosedLoop, ProtocolThroughThePipelineMeetsTheGoals) {
  const auto t0 = std::chrono::steady_clock::now();
  sim::ProtocolSetup ps;
  ps.autonomous_s = BEELINE_SANITIZED ? 3.0 : 4.0;
  ps.engagements = BEELINE_SANITIZED ? 3 : 18;
  const std::vector<sim::Engagement> engs = sim::protocol_engagements(ps);
  sim::TerrainScene scene(sim::protocol_terrain(1, 0));
  scene.cache_elevation(-200.0, ps.spacing_m * ps.engagements + 400.0, -250.0, 250.0, 0.5);
  sim::VisionSystem vision;
  std::string what;
  sim::VisionConfig vc;
  vc.raw_width = BEELINE_SANITIZED ? 320 : 480;
  vc.raw_height = BEELINE_SANITIZED ? 240 : 360;
  ASSERT_EQ(vision.setup(vc, &what), beeline::Status::ok) << what;
  sim::FlightSetup fs;
  ASSERT_TRUE(fs.control.current_estimate) << "the simulation's default";
  std::vector<sim::FlightResult> rs;
  long frames = 0, failed = 0;
  for (const sim::Engagement& e : engs) {
    rs.push_back(sim::fly(scene, &vision, fs, e));
    const sim::FlightResult& r = rs.back();
    ASSERT_EQ(r.status, beeline::Status::ok);
    frames += r.frames;
    failed += r.fits_failed;
    std::printf("  start %5.1f m, roll %6.1f deg, pitch %6.1f deg: response %5.2f s, steady-state %.3f m (vision: %5.2f s, %.3f m)%s\n",
                e.height_m, e.roll_rad * 57.29578, e.pitch_rad * 57.29578, r.response_s, r.steady_error_m,
                r.response_vision_s, r.steady_error_vision_m, r.crashed ? " CRASHED" : "");
  }
  const sim::ProtocolSummary m = sim::summarise(rs, fs.control_hz);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%d engagements, %ld frames (%ld fits failed), %.1f s: response %.2f s +- %.2f s (2 sigma, max %.2f s), "
              "steady-state %.3f m over %.1f s; on the vision estimate: %.2f s +- %.2f s, %.3f m\n",
              m.engagements, frames, failed, s, m.response_mean_s, m.response_2sigma_s, m.response_max_s,
              m.steady_error_m, m.steady_seconds, m.response_vision_mean_s, m.response_vision_2sigma_s,
              m.steady_error_vision_m);
  EXPECT_EQ(m.crashed, 0);
  EXPECT_EQ(m.reached, m.engagements);
  EXPECT_LE(m.response_mean_s, BEELINE_SANITIZED ? 3.0 : 1.45);
  // The goals: response at most 1.45 s, steady-state error at most 0.3 m.
  EXPECT_LE(m.steady_error_m, BEELINE_SANITIZED ? 1.5 : 0.3);
}

}  // namespace
