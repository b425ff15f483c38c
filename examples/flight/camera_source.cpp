// beeline-flight's live frame source: the two cameras through ports/libcamera.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "beeline/ports/capture.hpp"
#include "frame_source.hpp"

namespace beeline_flight {
namespace {

class CameraSource : public FrameSource {
 public:
  explicit CameraSource(const CameraOptions& o) : o_(o), t0_(std::chrono::steady_clock::now()), last_pair_(t0_) {}

  bool open(std::string& error) {
    beeline::ports::CaptureConfig c;
    c.front = o_.front;
    c.rear = o_.rear;
    c.width = o_.width;
    c.height = o_.height;
    c.fps = o_.fps;
    c.pairing.tolerance_ns = static_cast<std::int64_t>(o_.tolerance_us * 1000.0);
    if (cap_.open(c) != beeline::ports::CaptureStatus::ok || cap_.start() != beeline::ports::CaptureStatus::ok) {
      error = "cameras: " + cap_.last_error();
      return false;
    }
    return true;
  }

  SourceResult next(FrameInput& in) override {
    release();
    in = FrameInput{};
    in.index = index_++;
    const auto timeout = std::chrono::milliseconds(static_cast<long>(o_.stale_s * 1000.0));
    const beeline::ports::CaptureStatus s = cap_.next(pair_, timeout);
    const auto now = std::chrono::steady_clock::now();
    in.t_s = std::chrono::duration<double>(now - t0_).count();
    if (s == beeline::ports::CaptureStatus::ok) {
      held_ = true;
      last_pair_ = now;
      in.have_frame = true;
      in.front = pair_.front;
      in.rear = pair_.rear;
      in.skew_us = static_cast<double>(pair_.skew_ns) / 1000.0;
      in.has_timestamps = true;
      in.front_timestamp_ns = pair_.front_timestamp_ns;
      in.rear_timestamp_ns = pair_.rear_timestamp_ns;
      return SourceResult::frame;
    }
    if (s == beeline::ports::CaptureStatus::timeout &&
        std::chrono::duration<double>(now - last_pair_).count() < o_.lost_s)
      return SourceResult::no_frame;
    error_ = s == beeline::ports::CaptureStatus::timeout
                 ? "no frame pair for " + std::to_string(o_.lost_s) + " s: cameras lost (" + cap_.last_error() + ")"
                 : cap_.last_error();
    return SourceResult::lost;
  }

  void release() override {
    if (held_) cap_.release(pair_);
    held_ = false;
  }

  std::string summary() const override {
    const beeline::ports::PairingStats st = cap_.stats();
    char b[256];
    std::snprintf(b, sizeof b, "pairs %ld, dropped front %ld rear %ld, camera gaps front %ld rear %ld, skew max %.1f us",
                  st.pairs, st.dropped[0], st.dropped[1], st.missing[0], st.missing[1],
                  static_cast<double>(st.skew_max_abs_ns) / 1000.0);
    return b;
  }

  ~CameraSource() override {
    release();
    cap_.stop();
  }

 private:
  CameraOptions o_;
  beeline::ports::StereoCapture cap_;
  beeline::ports::CapturedPair pair_;
  bool held_ = false;
  long index_ = 0;
  std::chrono::steady_clock::time_point t0_, last_pair_;
};

}  // namespace

std::unique_ptr<FrameSource> open_cameras(const CameraOptions& o, std::string& error) {
  auto s = std::make_unique<CameraSource>(o);
  if (!s->open(error)) return nullptr;
  return s;
}

}  // namespace beeline_flight
