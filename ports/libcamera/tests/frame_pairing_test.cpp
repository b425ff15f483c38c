// FramePairer: jitter, drops on either side, reordering, a constant clock offset.
#include "beeline/ports/frame_pairing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace {

using beeline::ports::CameraSide;
using beeline::ports::DropReason;
using beeline::ports::FramePairer;
using beeline::ports::PairEvent;
using beeline::ports::PairingParams;
using beeline::ports::TimedFrame;

constexpr std::int64_t period_ns = 33333333;  // 30 Hz
constexpr std::int64_t us = 1000;

struct Arrival {
  CameraSide side;
  TimedFrame frame;
};

// Frame k of a camera: id = k, sequence = k, t = t0 + k T + jitter.
std::vector<Arrival> stream(CameraSide side, int frames, std::int64_t t0, std::int64_t jitter_ns, std::uint32_t seed,
                            const std::set<int>& skip = {}) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::int64_t> j(-jitter_ns, jitter_ns);
  std::vector<Arrival> v;
  for (int k = 0; k < frames; ++k) {
    const std::int64_t t = t0 + k * period_ns + (jitter_ns ? j(rng) : 0);
    if (skip.count(k)) continue;
    v.push_back({side, {static_cast<std::uint64_t>(k), t, k}});
  }
  return v;
}

// Front and rear frames interleaved as they would complete: by timestamp.
std::vector<Arrival> interleave(std::vector<Arrival> a, const std::vector<Arrival>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::stable_sort(a.begin(), a.end(),
                   [](const Arrival& x, const Arrival& y) { return x.frame.timestamp_ns < y.frame.timestamp_ns; });
  return a;
}

struct Outcome {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> pairs;  // (front id, rear id)
  std::vector<std::int64_t> skews;
  std::vector<PairEvent> drops;
};

Outcome run(FramePairer& p, const std::vector<Arrival>& arrivals, bool flush = true) {
  Outcome o;
  PairEvent e;
  auto drain = [&] {
    while (p.next(e)) {
      if (e.kind == PairEvent::pair) {
        o.pairs.emplace_back(e.front.id, e.rear.id);
        o.skews.push_back(e.skew_ns);
      } else {
        o.drops.push_back(e);
      }
    }
  };
  for (const Arrival& a : arrivals) {
    p.push(a.side, a.frame);
    drain();
  }
  if (flush) {
    p.flush();
    drain();
  }
  return o;
}

long drops(const Outcome& o, CameraSide side, DropReason why) {
  return static_cast<long>(std::count_if(o.drops.begin(), o.drops.end(),
                                         [&](const PairEvent& e) { return e.side == side && e.reason == why; }));
}

TEST(FramePairing, JitterWithinToleranceEveryFramePairsAndSkewIsReported) {
  const auto a = interleave(stream(CameraSide::front, 300, 1000000000, 50 * us, 1),
                            stream(CameraSide::rear, 300, 1000000000, 50 * us, 2));
  FramePairer p;  // 125 us
  const Outcome o = run(p, a);
  ASSERT_EQ(o.pairs.size(), 300u);
  for (std::size_t i = 0; i < o.pairs.size(); ++i) {
    EXPECT_EQ(o.pairs[i].first, i);
    EXPECT_EQ(o.pairs[i].second, i);
    EXPECT_LE(std::llabs(o.skews[i]), 100 * us);
  }
  EXPECT_TRUE(o.drops.empty());
  const auto& s = p.stats();
  EXPECT_EQ(s.pairs, 300);
  EXPECT_EQ(s.dropped[0] + s.dropped[1], 0);
  EXPECT_LE(s.skew_max_abs_ns, 100 * us);
  EXPECT_GT(s.skew_max_abs_ns, 50 * us);  // the jitter is seen, not hidden
  EXPECT_GT(s.skew_rms_ns, 20000.0);
  EXPECT_LT(std::fabs(s.skew_mean_ns), 10000.0);
}

TEST(FramePairing, SkewBeyondToleranceDropsBothFramesOfThatInstant) {
  auto f = stream(CameraSide::front, 10, 0, 0, 1);
  auto r = stream(CameraSide::rear, 10, 0, 0, 2);
  r[4].frame.timestamp_ns += 200 * us;  // rear frame 4 exposed 200 us late
  f[7].frame.timestamp_ns -= 126 * us;  // just beyond the tolerance
  FramePairer p;
  const Outcome o = run(p, interleave(f, r));
  EXPECT_EQ(o.pairs.size(), 8u);
  EXPECT_EQ(drops(o, CameraSide::front, DropReason::no_partner), 2);
  EXPECT_EQ(drops(o, CameraSide::rear, DropReason::no_partner), 2);
  // A tolerance of 250 us takes them.
  PairingParams wide;
  wide.tolerance_ns = 250 * us;
  FramePairer q(wide);
  EXPECT_EQ(run(q, interleave(f, r)).pairs.size(), 10u);
}

TEST(FramePairing, DropsOnEitherSideLoseOnlyTheirPartners) {
  const std::set<int> front_skips{3, 4, 17}, rear_skips{0, 9, 25, 26, 27};
  const auto a = interleave(stream(CameraSide::front, 40, 5000000, 30 * us, 3, front_skips),
                            stream(CameraSide::rear, 40, 5000000, 30 * us, 4, rear_skips));
  FramePairer p;
  const Outcome o = run(p, a);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> want;
  for (int k = 0; k < 40; ++k)
    if (!front_skips.count(k) && !rear_skips.count(k)) want.emplace_back(k, k);
  EXPECT_EQ(o.pairs, want);
  // The partners of the missing frames are dropped: rear 3, 4, 17; front 0, 9, 25, 26, 27.
  EXPECT_EQ(drops(o, CameraSide::rear, DropReason::no_partner) + drops(o, CameraSide::rear, DropReason::flushed), 3);
  EXPECT_EQ(drops(o, CameraSide::front, DropReason::no_partner) + drops(o, CameraSide::front, DropReason::flushed), 5);
  EXPECT_EQ(p.stats().dropped[0], 5);
  EXPECT_EQ(p.stats().dropped[1], 3);
  // The cameras' own drops, from the sequence numbers (a leading drop is not a gap).
  EXPECT_EQ(p.stats().missing[0], 3);
  EXPECT_EQ(p.stats().missing[1], 4);
}

TEST(FramePairing, AnyInterleavingOfTheTwoCamerasGivesTheSamePairs) {
  const auto f = stream(CameraSide::front, 30, 0, 40 * us, 5, {6});
  const auto r = stream(CameraSide::rear, 30, 0, 40 * us, 6, {20});
  std::vector<std::pair<std::uint64_t, std::uint64_t>> want;
  for (int k = 0; k < 30; ++k)
    if (k != 6 && k != 20) want.emplace_back(k, k);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    // A random merge that keeps each camera's own order.
    std::vector<Arrival> a;
    std::size_t i = 0, j = 0;
    while (i < f.size() || j < r.size()) {
      const bool take_front = j == r.size() || (i < f.size() && (rng() & 1u));
      a.push_back(take_front ? f[i++] : r[j++]);
    }
    PairingParams pp;
    pp.max_pending = 64;  // one camera may run far ahead in this test
    FramePairer p(pp);
    EXPECT_EQ(run(p, a).pairs, want) << "trial " << trial;
  }
  // All rear frames first, then all front frames.
  std::vector<Arrival> a = r;
  a.insert(a.end(), f.begin(), f.end());
  PairingParams pp;
  pp.max_pending = 64;
  FramePairer p(pp);
  EXPECT_EQ(run(p, a).pairs, want);
}

TEST(FramePairing, OutOfOrderFramesOfOneCameraNeedReorderDepth) {
  const auto f = stream(CameraSide::front, 20, 0, 20 * us, 8);
  const auto r = stream(CameraSide::rear, 20, 0, 20 * us, 9);
  std::vector<Arrival> a = interleave(f, r);
  // Front frame 8 completes after front frame 9 and rear frame 9.
  auto pos = [&](CameraSide s, std::uint64_t id) {
    return std::find_if(a.begin(), a.end(), [&](const Arrival& x) { return x.side == s && x.frame.id == id; });
  };
  const Arrival late = *pos(CameraSide::front, 8);
  a.erase(pos(CameraSide::front, 8));
  a.insert(std::max(pos(CameraSide::rear, 9), pos(CameraSide::front, 9)) + 1, late);
  PairingParams pp;
  pp.reorder_depth = 1;
  FramePairer p(pp);
  const Outcome o = run(p, a);
  EXPECT_EQ(o.pairs.size(), 20u);
  EXPECT_TRUE(o.drops.empty());
  // Without reordering allowed, the late frame and its partner are lost, nothing else.
  FramePairer q;
  const Outcome oq = run(q, a);
  EXPECT_EQ(oq.pairs.size(), 19u);
  EXPECT_EQ(drops(oq, CameraSide::front, DropReason::late), 1);
  EXPECT_EQ(drops(oq, CameraSide::rear, DropReason::no_partner), 1);
  EXPECT_EQ(q.stats().late[0], 1);
}

// A camera that delivers a frame again (its timestamp repeated, a stuck
// driver) or a frame stamped before the last one decided (a clock that went
// backwards): such frames are dropped and never paired, so no pair
// repeats an exposure or goes back in time; the camera's frames after them
// pair as before.
TEST(FramePairing, RepeatedOrBackwardTimestampsAreDroppedNotPaired) {
  const auto f = stream(CameraSide::front, 20, 0, 10 * us, 21);
  auto r = stream(CameraSide::rear, 20, 0, 10 * us, 22);
  std::vector<Arrival> a = interleave(f, r);
  // After rear frame 6: rear frame 6 again (same timestamp), then one stamped 3 periods back.
  auto after = std::find_if(a.begin(), a.end(), [](const Arrival& x) { return x.side == CameraSide::rear && x.frame.id == 6; });
  ASSERT_NE(after, a.end());
  Arrival again = *after;
  again.frame.id = 100;
  Arrival back = *after;
  back.frame.id = 101;
  back.frame.timestamp_ns -= 3 * period_ns;
  after = a.insert(after + 1, again);
  a.insert(after + 1, back);
  FramePairer p;
  std::vector<std::int64_t> front_t, rear_t;
  PairEvent e;
  long dropped = 0;
  for (const Arrival& x : a) {
    p.push(x.side, x.frame);
    while (p.next(e)) {
      if (e.kind == PairEvent::pair) {
        EXPECT_NE(e.rear.id, 100u);
        EXPECT_NE(e.rear.id, 101u);
        if (!rear_t.empty()) {
          EXPECT_GT(e.rear.timestamp_ns, rear_t.back());
          EXPECT_GT(e.front.timestamp_ns, front_t.back());
        }
        front_t.push_back(e.front.timestamp_ns);
        rear_t.push_back(e.rear.timestamp_ns);
      } else {
        EXPECT_EQ(e.side, CameraSide::rear);
        EXPECT_TRUE(e.rear.id == 100 || e.rear.id == 101) << e.rear.id;
        ++dropped;
      }
    }
  }
  EXPECT_EQ(dropped, 2) << "both dropped (late, or without a partner when still pending)";
  EXPECT_GE(p.stats().late[1], 1) << "the one stamped behind a decided frame is late";
  EXPECT_EQ(rear_t.size(), 20u) << "every real frame still paired";
}

TEST(FramePairing, ConstantClockOffsetIsEstimatedDespiteAnEarlyDrop) {
  const std::int64_t offset = 11 * 1000 * us + 321 * us;  // rear clock 11.321 ms ahead (under T / 2)
  const auto f = stream(CameraSide::front, 100, 2000000000, 40 * us, 10, {50});
  const auto r = stream(CameraSide::rear, 100, 2000000000 + offset, 40 * us, 11, {1, 70});
  // Without the offset nothing pairs: every frame is dropped.
  {
    FramePairer p;
    const Outcome o = run(p, interleave(f, r));
    EXPECT_EQ(o.pairs.size(), 0u);
    EXPECT_EQ(p.stats().dropped[0] + p.stats().dropped[1], 99 + 98);
  }
  PairingParams pp;
  pp.estimate_offset = true;
  FramePairer p(pp);
  const Outcome o = run(p, interleave(f, r));
  std::vector<std::pair<std::uint64_t, std::uint64_t>> want;
  for (int k = 0; k < 100; ++k)
    if (k != 50 && k != 1 && k != 70) want.emplace_back(k, k);
  EXPECT_EQ(o.pairs, want);
  EXPECT_TRUE(p.stats().offset_acquired);
  EXPECT_NEAR(static_cast<double>(p.stats().clock_offset_ns), static_cast<double>(offset), 40.0 * us);
  for (std::int64_t s : o.skews) EXPECT_LE(std::llabs(s), 125 * us);
  // A known offset given as it is, without estimation, pairs the same frames.
  PairingParams known;
  known.clock_offset_ns = offset;
  FramePairer k(known);
  EXPECT_EQ(run(k, interleave(f, r)).pairs, want);
}

TEST(FramePairing, ClockOffsetDriftIsFollowed) {
  // The rear clock runs 20 ppm fast: 0.67 us per frame, 200 us after 300 frames.
  std::vector<Arrival> f = stream(CameraSide::front, 300, 0, 10 * us, 12);
  std::vector<Arrival> r = stream(CameraSide::rear, 300, 3000 * us, 10 * us, 13);
  for (Arrival& x : r) x.frame.timestamp_ns += x.frame.timestamp_ns / 50000;
  PairingParams pp;
  pp.estimate_offset = true;
  FramePairer p(pp);
  EXPECT_EQ(run(p, interleave(f, r)).pairs.size(), 300u);
  pp.offset_gain = 0.0;  // fixed after acquisition: the drift walks out of the tolerance
  FramePairer q(pp);
  EXPECT_LT(run(q, interleave(f, r)).pairs.size(), 250u);
}

TEST(FramePairing, StalledCameraOverflowsAndFlushReturnsEveryFrame) {
  auto f = stream(CameraSide::front, 30, 0, 0, 14);
  auto r = stream(CameraSide::rear, 10, 0, 0, 15);  // the rear camera stops after 10 frames
  PairingParams pp;
  pp.max_pending = 4;
  FramePairer p(pp);
  const Outcome o = run(p, interleave(f, r), false);
  EXPECT_EQ(o.pairs.size(), 10u);
  EXPECT_EQ(p.pending(CameraSide::front), 4u);
  EXPECT_EQ(drops(o, CameraSide::front, DropReason::overflow), 16);
  p.flush();
  PairEvent e;
  long flushed = 0;
  while (p.next(e)) flushed += e.kind == PairEvent::drop && e.reason == DropReason::flushed;
  EXPECT_EQ(flushed, 4);
  EXPECT_EQ(p.pending(CameraSide::front), 0u);
  EXPECT_EQ(p.stats().dropped[0], 20);  // every front frame is accounted for: 10 paired, 20 dropped
}

TEST(FramePairing, ParamsAreChecked) {
  PairingParams p;
  EXPECT_STREQ(beeline::ports::check_pairing_params(p), "");
  p.tolerance_ns = -1;
  EXPECT_STRNE(beeline::ports::check_pairing_params(p), "");
  p = PairingParams{};
  p.reorder_depth = 8;
  p.max_pending = 8;
  EXPECT_STRNE(beeline::ports::check_pairing_params(p), "");
  p = PairingParams{};
  p.offset_gain = 2.0;
  EXPECT_STRNE(beeline::ports::check_pairing_params(p), "");
}

}  // namespace
