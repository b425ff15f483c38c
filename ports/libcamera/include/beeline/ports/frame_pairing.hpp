// Pairs front and rear camera frames by their sensor timestamps: a pure
// component (no libcamera, no clock, no threads), so that its logic is tested
// on its own. ports/libcamera feeds it each completed request's
// controls::SensorTimestamp; the flight application gets the pairs.
//
// A frame is (id, timestamp_ns): id is the caller's handle (for the capture,
// the request), the timestamp the start of exposure in ns. A front frame at
// t_f and a rear frame at t_r pair when
//     |skew| <= tolerance_ns,   skew = (t_r - clock_offset) - t_f,
// the chapter's rig kept |skew| within 125 us (the default tolerance).
//
// Each side keeps its pending frames sorted by timestamp, so frames of the
// two cameras may arrive in any interleaving. Decisions are made on the
// oldest pending frame of each side: within tolerance, a pair; otherwise the
// older of the two has no partner (its partner was dropped by its camera or
// will never come) and is dropped. Out-of-order frames of the same camera
// are handled when reorder_depth > 0: a decision then waits until each side
// has more than reorder_depth frames pending (a latency of reorder_depth
// frames). libcamera completes one camera's requests in order, so the
// default is 0 (no latency); a frame older than one already decided on is
// then dropped as late. At most max_pending frames wait per side (a stopped
// or lost camera): beyond that the oldest is dropped.
//
// Clock offset: the constant difference between the two cameras' timestamp
// clocks (rear minus front), given (clock_offset_ns), or estimated when
// estimate_offset: from the first acquire_frames frames of each side, the
// median over front frames of the difference to the nearest rear frame (a
// median, so a dropped frame at the start does not bias it); afterwards it
// follows the skew of accepted pairs with gain offset_gain (slow drift). The
// estimate is ambiguous by whole frame periods, so the true offset must be
// under half a frame period. Leave it off when both cameras stamp with the
// same clock (libcamera on one board: CLOCK_MONOTONIC for both) and the
// skew is to be checked as it is.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <limits>
#include <vector>

namespace beeline::ports {

enum class CameraSide : unsigned char { front = 0, rear = 1 };

constexpr const char* to_string(CameraSide s) noexcept { return s == CameraSide::front ? "front" : "rear"; }

struct TimedFrame {
  std::uint64_t id = 0;
  std::int64_t timestamp_ns = 0;
  std::int64_t sequence = -1;  // the camera's frame counter (FrameMetadata::sequence); < 0: unknown
};

struct PairingParams {
  std::int64_t tolerance_ns = 125000;  // the chapter's 125 us
  std::int64_t clock_offset_ns = 0;    // rear clock minus front clock (initial value when estimated)
  bool estimate_offset = false;
  int acquire_frames = 8;      // frames per side for the initial offset estimate
  double offset_gain = 1.0 / 16.0;  // tracking gain on each accepted pair's skew (0: fixed after acquisition)
  int reorder_depth = 0;       // frames of the same camera that may arrive out of order
  int max_pending = 8;         // frames waiting per side before the oldest is dropped
};

// "" when valid, else what is wrong.
inline const char* check_pairing_params(const PairingParams& p) noexcept {
  if (p.tolerance_ns < 0) return "tolerance_ns must be >= 0";
  if (p.acquire_frames < 1 || p.acquire_frames > 1000) return "acquire_frames must be 1 to 1000";
  if (!(p.offset_gain >= 0.0 && p.offset_gain <= 1.0)) return "offset_gain must be 0 to 1";
  if (p.reorder_depth < 0 || p.reorder_depth > 64) return "reorder_depth must be 0 to 64";
  if (p.max_pending < p.reorder_depth + 1 || p.max_pending > 1024) return "max_pending must be reorder_depth + 1 to 1024";
  return "";
}

enum class DropReason : unsigned char {
  no_partner,  // the other camera has no frame within tolerance of this one
  late,        // arrived after a newer frame of the same camera was decided on
  overflow,    // more than max_pending frames waiting (the other camera stalled)
  flushed      // still pending at flush()
};

constexpr const char* to_string(DropReason r) noexcept {
  switch (r) {
    case DropReason::no_partner: return "no partner";
    case DropReason::late: return "late";
    case DropReason::overflow: return "overflow";
    case DropReason::flushed: return "flushed";
  }
  return "unknown";
}

struct PairEvent {
  enum Kind : unsigned char { pair, drop } kind = pair;
  TimedFrame front;  // pair: both; drop: the side's frame
  TimedFrame rear;
  CameraSide side = CameraSide::front;  // drop only
  DropReason reason = DropReason::no_partner;
  std::int64_t skew_ns = 0;  // pair: (t_rear - offset) - t_front
};

struct PairingStats {
  long pairs = 0;
  long dropped[2] = {0, 0};  // per CameraSide, every reason
  long late[2] = {0, 0};     // of which late
  long overflow[2] = {0, 0};  // of which overflow
  long missing[2] = {0, 0};   // frames the camera itself skipped: gaps in TimedFrame::sequence
  double skew_mean_ns = 0.0;
  double skew_rms_ns = 0.0;
  std::int64_t skew_max_abs_ns = 0;
  std::int64_t last_skew_ns = 0;
  std::int64_t clock_offset_ns = 0;
  bool offset_acquired = false;
};

class FramePairer {
 public:
  explicit FramePairer(const PairingParams& p = {}) { reset(p); }

  void reset(const PairingParams& p) {
    params_ = p;
    for (auto& q : pending_) q.clear();
    for (auto& v : acquire_) v.clear();
    for (auto& d : decided_) d = std::numeric_limits<std::int64_t>::min();
    for (auto& q : last_sequence_) q = -1;
    events_.clear();
    stats_ = PairingStats{};
    offset_ = static_cast<double>(p.clock_offset_ns);
    stats_.clock_offset_ns = p.clock_offset_ns;
    acquired_ = !p.estimate_offset;
    stats_.offset_acquired = acquired_;
    skew_sum_ = skew_sum2_ = 0.0;
  }

  // One completed frame of one camera; the resulting pairs and drops are
  // then read with next().
  void push(CameraSide side, const TimedFrame& f) {
    const int s = static_cast<int>(side);
    if (f.sequence >= 0) {
      if (last_sequence_[s] >= 0 && f.sequence > last_sequence_[s] + 1)
        stats_.missing[s] += static_cast<long>(f.sequence - last_sequence_[s] - 1);
      last_sequence_[s] = std::max(last_sequence_[s], f.sequence);
    }
    if (f.timestamp_ns <= decided_[s]) {
      drop(side, f, DropReason::late);
      return;
    }
    auto& q = pending_[s];
    q.insert(std::upper_bound(q.begin(), q.end(), f,
                              [](const TimedFrame& a, const TimedFrame& b) { return a.timestamp_ns < b.timestamp_ns; }),
             f);
    if (!acquired_) {
      acquire_[s].push_back(f.timestamp_ns);
      if (acquire_[s].size() > static_cast<std::size_t>(params_.acquire_frames))  // keep the latest
        acquire_[s].erase(acquire_[s].begin());
      try_acquire();
      if (!acquired_) {
        // Until the offset is known nothing is decided, but the queues stay bounded.
        const std::size_t cap = static_cast<std::size_t>(std::max(params_.max_pending, params_.acquire_frames + 1));
        while (q.size() > cap) pop_drop(s, DropReason::overflow);
        return;
      }
    }
    match();
    while (static_cast<int>(q.size()) > params_.max_pending) pop_drop(s, DropReason::overflow);
  }

  // Drops everything pending (at shutdown, so that every frame is given back).
  // Frames still waiting for the reorder window are matched first.
  void flush() {
    if (acquired_) match(1);
    for (int s = 0; s < 2; ++s)
      while (!pending_[s].empty()) pop_drop(s, DropReason::flushed);
  }

  bool next(PairEvent& e) {
    if (events_.empty()) return false;
    e = events_.front();
    events_.pop_front();
    return true;
  }

  std::size_t pending(CameraSide side) const noexcept { return pending_[static_cast<int>(side)].size(); }
  const PairingStats& stats() const noexcept { return stats_; }
  const PairingParams& params() const noexcept { return params_; }

 private:
  std::int64_t offset_ns() const noexcept { return static_cast<std::int64_t>(std::llround(offset_)); }

  void match(std::size_t need = 0) {
    auto& fq = pending_[0];
    auto& rq = pending_[1];
    if (need == 0) need = static_cast<std::size_t>(params_.reorder_depth) + 1;
    while (fq.size() >= need && rq.size() >= need) {
      const TimedFrame f = fq.front();
      const TimedFrame r = rq.front();
      const std::int64_t skew = (r.timestamp_ns - offset_ns()) - f.timestamp_ns;
      if (std::llabs(skew) <= params_.tolerance_ns) {
        fq.pop_front();
        rq.pop_front();
        decided_[0] = f.timestamp_ns;
        decided_[1] = r.timestamp_ns;
        PairEvent e;
        e.kind = PairEvent::pair;
        e.front = f;
        e.rear = r;
        e.skew_ns = skew;
        events_.push_back(e);
        record_skew(skew);
        if (params_.estimate_offset) offset_ += params_.offset_gain * static_cast<double>(skew);
        stats_.clock_offset_ns = offset_ns();
      } else if (skew < 0) {
        pop_drop(1, DropReason::no_partner);  // the rear frame is older than any front frame to come
      } else {
        pop_drop(0, DropReason::no_partner);
      }
    }
  }

  void try_acquire() {
    const auto& fa = acquire_[0];
    const auto& ra = acquire_[1];
    const std::size_t n = static_cast<std::size_t>(params_.acquire_frames);
    if (fa.size() < n || ra.size() < n) return;
    std::vector<std::int64_t> rs(ra.begin(), ra.end());
    std::sort(rs.begin(), rs.end());
    std::vector<std::int64_t> d;
    d.reserve(fa.size());
    for (std::int64_t tf : fa) {
      auto it = std::lower_bound(rs.begin(), rs.end(), tf);
      std::int64_t best = 0;
      bool have = false;
      if (it != rs.end()) {
        best = *it - tf;
        have = true;
      }
      if (it != rs.begin()) {
        const std::int64_t b = *(it - 1) - tf;
        if (!have || std::llabs(b) < std::llabs(best)) best = b;
        have = true;
      }
      if (have) d.push_back(best);
    }
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    offset_ = static_cast<double>(d[d.size() / 2]);
    stats_.clock_offset_ns = offset_ns();
    acquired_ = true;
    stats_.offset_acquired = true;
    for (auto& v : acquire_) v.clear();
  }

  void pop_drop(int s, DropReason why) {
    const TimedFrame f = pending_[s].front();
    pending_[s].pop_front();
    decided_[s] = std::max(decided_[s], f.timestamp_ns);
    drop(static_cast<CameraSide>(s), f, why);
  }

  void drop(CameraSide side, const TimedFrame& f, DropReason why) {
    const int s = static_cast<int>(side);
    PairEvent e;
    e.kind = PairEvent::drop;
    e.side = side;
    e.reason = why;
    (side == CameraSide::front ? e.front : e.rear) = f;
    events_.push_back(e);
    ++stats_.dropped[s];
    if (why == DropReason::late) ++stats_.late[s];
    if (why == DropReason::overflow) ++stats_.overflow[s];
  }

  void record_skew(std::int64_t skew) {
    ++stats_.pairs;
    skew_sum_ += static_cast<double>(skew);
    skew_sum2_ += static_cast<double>(skew) * static_cast<double>(skew);
    const double n = static_cast<double>(stats_.pairs);
    stats_.skew_mean_ns = skew_sum_ / n;
    stats_.skew_rms_ns = std::sqrt(skew_sum2_ / n);
    stats_.skew_max_abs_ns = std::max(stats_.skew_max_abs_ns, static_cast<std::int64_t>(std::llabs(skew)));
    stats_.last_skew_ns = skew;
  }

  PairingParams params_;
  std::deque<TimedFrame> pending_[2];
  std::vector<std::int64_t> acquire_[2];
  std::int64_t decided_[2] = {0, 0};
  std::int64_t last_sequence_[2] = {-1, -1};
  std::deque<PairEvent> events_;
  PairingStats stats_;
  double offset_ = 0.0;
  bool acquired_ = true;
  double skew_sum_ = 0.0, skew_sum2_ = 0.0;
};

}  // namespace beeline::ports
