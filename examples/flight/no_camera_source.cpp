// beeline-flight built without libcamera: only --replay.
#include "frame_source.hpp"

namespace beeline_flight {

std::unique_ptr<FrameSource> open_cameras(const CameraOptions&, std::string& error) {
  error = "cameras: this beeline-flight was built without libcamera (install libcamera-dev and rebuild); use --replay DIR";
  return nullptr;
}

}  // namespace beeline_flight
