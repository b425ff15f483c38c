// Two-camera capture with libcamera (the front and the rear camera of the
// coaxial rig), paired by sensor timestamp (frame_pairing.hpp).
//
// Built against Debian 12's libcamera 0.0.3 using only API that current
// libcamera also has (Raspberry Pi OS): CameraManager, Camera::acquire,
// generateConfiguration({StreamRole::Viewfinder}), configure, FrameBufferAllocator,
// createRequest, queueRequest, start(&controls), requestCompleted,
// Request::reuse(Request::ReuseBuffers), controls::SensorTimestamp,
// controls::FrameDurationLimits, ControlList::get returning std::optional.
// libcamera's types stay in capture.cpp, so this header needs only C++17.
//
// Each camera gets one stream in a format whose first plane is 8-bit grey or
// luma (YUV420, then NV12, NV21, YVU420, R8), at the requested size and a
// fixed frame duration of 1/fps (FrameDurationLimits {d, d}). Buffers are
// mmap'ed once (the fd, offset and length of plane 0), and a pair's images
// are views into them: no copies. A pair holds both requests until
// release(); frames dropped by the pairing are requeued at once.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "beeline/core/image.hpp"
#include "beeline/ports/frame_pairing.hpp"

namespace beeline::ports {

enum class CaptureStatus : unsigned char {
  ok = 0,
  bad_config,        // size, fps or buffer count out of range, bad pairing params
  manager_failed,    // CameraManager::start failed
  no_camera,         // libcamera lists no camera
  one_camera,        // only one camera: the rig needs two
  camera_not_found,  // an id or index that does not name a camera
  same_camera,       // front and rear name the same camera
  acquire_failed,    // the camera is in use by another process
  configure_failed,  // the camera refused the configuration
  unsupported_format,  // no 8-bit grey / luma format at that size
  buffer_failed,     // allocation, mapping or request creation failed
  start_failed,
  timeout,           // next(): no pair within the timeout
  disconnected,      // a camera was unplugged or failed
  not_started        // next() before start(), or after stop()
};

const char* to_string(CaptureStatus s) noexcept;

struct CaptureConfig {
  std::string front = "0";  // libcamera camera id, or an index into the camera list
  std::string rear = "1";
  int width = 640;
  int height = 480;
  double fps = 30.0;
  int buffers = 4;  // per camera
  PairingParams pairing;
};

struct CapturedPair {
  ImageView<const std::uint8_t> front;  // the Y (grey) planes, valid until release()
  ImageView<const std::uint8_t> rear;
  std::int64_t front_timestamp_ns = 0;  // controls::SensorTimestamp
  std::int64_t rear_timestamp_ns = 0;
  std::int64_t skew_ns = 0;             // as FramePairer reports it
  std::uint32_t front_sequence = 0;
  std::uint32_t rear_sequence = 0;
  std::uint64_t front_token = 0;  // the requests, for release()
  std::uint64_t rear_token = 0;
};

class StereoCapture {
 public:
  StereoCapture();
  ~StereoCapture();  // stop()
  StereoCapture(const StereoCapture&) = delete;
  StereoCapture& operator=(const StereoCapture&) = delete;

  // Starts libcamera, finds both cameras, acquires, configures, allocates
  // and maps their buffers. On failure everything taken is given back and
  // last_error() says what happened and which cameras there are.
  CaptureStatus open(const CaptureConfig& config);
  // Queues every request and starts both cameras.
  CaptureStatus start();
  // Waits up to `timeout` for the next pair. Call release(pair) when done
  // with its images (before the next call to keep the buffers circulating).
  CaptureStatus next(CapturedPair& pair, std::chrono::milliseconds timeout);
  void release(const CapturedPair& pair);
  // Stops both cameras, unmaps and frees the buffers, releases the cameras
  // and stops libcamera. Idempotent.
  void stop();

  PairingStats stats() const;
  // The cameras' ids as libcamera names them (after open()).
  std::string front_id() const;
  std::string rear_id() const;
  const std::string& last_error() const noexcept { return error_; }

  // The ids of the cameras libcamera finds (starts and stops a CameraManager;
  // not while a StereoCapture is open).
  static std::vector<std::string> list_cameras(std::string* error = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string error_;
};

}  // namespace beeline::ports
