// StereoCapture on libcamera: see capture.hpp.
#include "beeline/ports/capture.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <utility>

#include <libcamera/libcamera.h>

namespace beeline::ports {

const char* to_string(CaptureStatus s) noexcept {
  switch (s) {
    case CaptureStatus::ok: return "ok";
    case CaptureStatus::bad_config: return "bad capture configuration";
    case CaptureStatus::manager_failed: return "libcamera camera manager failed to start";
    case CaptureStatus::no_camera: return "no camera found";
    case CaptureStatus::one_camera: return "only one camera found";
    case CaptureStatus::camera_not_found: return "camera not found";
    case CaptureStatus::same_camera: return "front and rear are the same camera";
    case CaptureStatus::acquire_failed: return "camera in use";
    case CaptureStatus::configure_failed: return "camera configuration refused";
    case CaptureStatus::unsupported_format: return "no 8-bit grey or YUV format";
    case CaptureStatus::buffer_failed: return "buffer allocation or mapping failed";
    case CaptureStatus::start_failed: return "camera start failed";
    case CaptureStatus::timeout: return "no frame pair in time";
    case CaptureStatus::disconnected: return "camera disconnected";
    case CaptureStatus::not_started: return "capture not started";
  }
  return "unknown capture status";
}

namespace {

namespace lc = libcamera;

bool all_digits(const std::string& s) {
  return !s.empty() && s.size() < 4 && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
}

std::string id_list(const std::vector<std::shared_ptr<lc::Camera>>& cams) {
  std::string s;
  for (std::size_t i = 0; i < cams.size(); ++i) s += (i ? ", " : "") + std::to_string(i) + ": " + cams[i]->id();
  return s.empty() ? "none" : s;
}

bool luma_first(const lc::PixelFormat& f) {
  return f == lc::formats::YUV420 || f == lc::formats::NV12 || f == lc::formats::NV21 || f == lc::formats::YVU420 ||
         f == lc::formats::R8;
}

struct Mapping {
  void* base = MAP_FAILED;
  std::size_t length = 0;
  const std::uint8_t* y = nullptr;
};

}  // namespace

struct StereoCapture::Impl {
  struct Cam {
    std::shared_ptr<lc::Camera> camera;
    std::unique_ptr<lc::CameraConfiguration> config;
    std::unique_ptr<lc::FrameBufferAllocator> allocator;
    lc::Stream* stream = nullptr;
    std::vector<std::unique_ptr<lc::Request>> requests;
    std::map<const lc::FrameBuffer*, Mapping> maps;
    int width = 0, height = 0;
    std::ptrdiff_t stride = 0;
    bool acquired = false, started = false;
  };

  std::unique_ptr<lc::CameraManager> cm;
  Cam cams[2];
  CaptureConfig cfg;
  FramePairer pairer;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<std::pair<int, lc::Request*>> completed;  // (side, request), guarded by mutex
  bool disconnected = false;                           // guarded by mutex
  bool running = false;
  std::map<std::uint64_t, lc::Request*> by_token;  // request cookie -> request

  void on_complete(int side, lc::Request* r) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      completed.emplace_back(side, r);
    }
    cv.notify_one();
  }
  void on_front(lc::Request* r) { on_complete(0, r); }
  void on_rear(lc::Request* r) { on_complete(1, r); }
  void on_disconnect() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      disconnected = true;
    }
    cv.notify_one();
  }

  void requeue(lc::Request* r) {
    if (!running) return;
    const int side = static_cast<int>(r->cookie() >> 32);
    r->reuse(lc::Request::ReuseBuffers);
    cams[side].camera->queueRequest(r);
  }

  void teardown() {
    for (int s = 0; s < 2; ++s) {
      Cam& c = cams[s];
      if (c.started && c.camera) c.camera->stop();  // completes the pending requests as cancelled
      c.started = false;
    }
    running = false;
    if (cams[0].camera) {
      cams[0].camera->requestCompleted.disconnect(this);
      cams[0].camera->disconnected.disconnect(this);
    }
    if (cams[1].camera) {
      cams[1].camera->requestCompleted.disconnect(this);
      cams[1].camera->disconnected.disconnect(this);
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      completed.clear();
    }
    pairer.flush();
    PairEvent e;
    while (pairer.next(e)) {
    }
    by_token.clear();
    for (Cam& c : cams) {
      c.requests.clear();
      for (auto& [buf, m] : c.maps)
        if (m.base != MAP_FAILED) ::munmap(m.base, m.length);
      c.maps.clear();
      if (c.allocator && c.stream) c.allocator->free(c.stream);
      c.allocator.reset();
      c.config.reset();
      c.stream = nullptr;
      if (c.acquired && c.camera) c.camera->release();
      c.acquired = false;
      c.camera.reset();
    }
    if (cm) cm->stop();
    cm.reset();
  }
};

StereoCapture::StereoCapture() : impl_(std::make_unique<Impl>()) {}
StereoCapture::~StereoCapture() { stop(); }

std::vector<std::string> StereoCapture::list_cameras(std::string* error) {
  std::vector<std::string> ids;
  lc::CameraManager cm;
  if (int r = cm.start(); r != 0) {
    if (error) *error = "libcamera: CameraManager::start failed: " + std::string(std::strerror(-r));
    return ids;
  }
  for (const auto& c : cm.cameras()) ids.push_back(c->id());
  cm.stop();
  return ids;
}

CaptureStatus StereoCapture::open(const CaptureConfig& config) {
  stop();
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  auto fail = [&](CaptureStatus s, const std::string& msg) {
    error_ = msg;
    m.teardown();
    return s;
  };
  if (config.width < 16 || config.width > 8192 || config.height < 16 || config.height > 8192)
    return fail(CaptureStatus::bad_config, "capture size must be 16 to 8192 pixels each way");
  if (!(config.fps >= 0.1 && config.fps <= 1000.0)) return fail(CaptureStatus::bad_config, "fps must be 0.1 to 1000");
  if (config.buffers < 2 || config.buffers > 32) return fail(CaptureStatus::bad_config, "buffers must be 2 to 32");
  if (const char* e = check_pairing_params(config.pairing); *e)
    return fail(CaptureStatus::bad_config, std::string("pairing: ") + e);
  m.cfg = config;
  m.pairer.reset(config.pairing);

  m.cm = std::make_unique<lc::CameraManager>();
  if (int r = m.cm->start(); r != 0) {
    m.cm.reset();
    return fail(CaptureStatus::manager_failed, "libcamera: CameraManager::start failed: " + std::string(std::strerror(-r)));
  }
  const std::vector<std::shared_ptr<lc::Camera>> all = m.cm->cameras();
  if (all.empty())
    return fail(CaptureStatus::no_camera,
                "no camera found: libcamera lists 0 cameras; the rig needs two (front and rear). Check the cables and "
                "the camera overlays, and that `cam --list` (or rpicam-hello --list-cameras) shows both");
  if (all.size() == 1)
    return fail(CaptureStatus::one_camera, "only one camera found (" + all[0]->id() +
                                               "): the rig needs two, front and rear; check the second camera's cable "
                                               "and overlay");
  const std::string names[2] = {config.front, config.rear};
  for (int s = 0; s < 2; ++s) {
    std::shared_ptr<lc::Camera> cam;
    if (all_digits(names[s])) {
      const std::size_t i = static_cast<std::size_t>(std::stoul(names[s]));
      if (i < all.size()) cam = all[i];
    } else {
      cam = m.cm->get(names[s]);
    }
    if (!cam)
      return fail(CaptureStatus::camera_not_found, std::string(s ? "rear" : "front") + " camera '" + names[s] +
                                                       "' not found; cameras: " + id_list(all));
    m.cams[s].camera = cam;
  }
  if (m.cams[0].camera == m.cams[1].camera)
    return fail(CaptureStatus::same_camera, "front and rear both name camera " + m.cams[0].camera->id());

  for (int s = 0; s < 2; ++s) {
    Impl::Cam& c = m.cams[s];
    const std::string who = std::string(s ? "rear" : "front") + " camera " + c.camera->id();
    if (c.camera->acquire() != 0) return fail(CaptureStatus::acquire_failed, who + ": in use by another process");
    c.acquired = true;
    c.config = c.camera->generateConfiguration({lc::StreamRole::Viewfinder});
    if (!c.config || c.config->size() != 1) return fail(CaptureStatus::configure_failed, who + ": no viewfinder stream");
    lc::StreamConfiguration& sc = c.config->at(0);
    sc.size.width = static_cast<unsigned int>(config.width);
    sc.size.height = static_cast<unsigned int>(config.height);
    sc.bufferCount = static_cast<unsigned int>(config.buffers);
    // The first format with a luma plane first that the camera offers.
    const std::vector<lc::PixelFormat> offered = sc.formats().pixelformats();
    bool chosen = false;
    for (const lc::PixelFormat& want :
         {lc::formats::YUV420, lc::formats::NV12, lc::formats::NV21, lc::formats::YVU420, lc::formats::R8}) {
      if (std::find(offered.begin(), offered.end(), want) != offered.end()) {
        sc.pixelFormat = want;
        chosen = true;
        break;
      }
    }
    if (!chosen) sc.pixelFormat = lc::formats::YUV420;  // let validate() say
    if (c.config->validate() == lc::CameraConfiguration::Invalid)
      return fail(CaptureStatus::configure_failed, who + ": configuration " + sc.toString() + " is invalid");
    if (!luma_first(sc.pixelFormat)) {
      std::string fmts;
      for (const lc::PixelFormat& f : offered) fmts += (fmts.empty() ? "" : ", ") + f.toString();
      return fail(CaptureStatus::unsupported_format,
                  who + ": no 8-bit grey or YUV format (validate chose " + sc.pixelFormat.toString() + "; offered: " +
                      (fmts.empty() ? std::string("none") : fmts) + ")");
    }
    if (sc.size.width != static_cast<unsigned int>(config.width) || sc.size.height != static_cast<unsigned int>(config.height))
      return fail(CaptureStatus::configure_failed, who + ": " + std::to_string(config.width) + "x" +
                                                       std::to_string(config.height) + " not available (nearest " +
                                                       sc.size.toString() + ")");
    if (c.camera->configure(c.config.get()) != 0)
      return fail(CaptureStatus::configure_failed, who + ": configure(" + sc.toString() + ") refused");
    c.stream = sc.stream();
    c.width = static_cast<int>(sc.size.width);
    c.height = static_cast<int>(sc.size.height);
    c.stride = static_cast<std::ptrdiff_t>(sc.stride);
    c.allocator = std::make_unique<lc::FrameBufferAllocator>(c.camera);
    if (c.allocator->allocate(c.stream) < 0) return fail(CaptureStatus::buffer_failed, who + ": cannot allocate buffers");
    std::uint64_t k = 0;
    for (const std::unique_ptr<lc::FrameBuffer>& b : c.allocator->buffers(c.stream)) {
      if (b->planes().empty()) return fail(CaptureStatus::buffer_failed, who + ": buffer without planes");
      const lc::FrameBuffer::Plane& p = b->planes()[0];
      const std::size_t offset = p.offset == lc::FrameBuffer::Plane::kInvalidOffset ? 0 : p.offset;
      Mapping mp;
      mp.length = offset + p.length;
      mp.base = ::mmap(nullptr, mp.length, PROT_READ, MAP_SHARED, p.fd.get(), 0);
      if (mp.base == MAP_FAILED)
        return fail(CaptureStatus::buffer_failed, who + ": cannot map a buffer: " + std::string(std::strerror(errno)));
      mp.y = static_cast<const std::uint8_t*>(mp.base) + offset;
      if (c.stride < c.width ||
          static_cast<std::size_t>(c.stride) * static_cast<std::size_t>(c.height - 1) + static_cast<std::size_t>(c.width) > p.length) {
        ::munmap(mp.base, mp.length);
        return fail(CaptureStatus::buffer_failed, who + ": plane 0 smaller than the image");
      }
      c.maps[b.get()] = mp;
      // The cookie says the side (high half) and the buffer (low half).
      std::unique_ptr<lc::Request> r = c.camera->createRequest((static_cast<std::uint64_t>(s) << 32) | k++);
      if (!r || r->addBuffer(c.stream, b.get()) != 0)
        return fail(CaptureStatus::buffer_failed, who + ": cannot create a request");
      m.by_token[r->cookie()] = r.get();
      c.requests.push_back(std::move(r));
    }
  }
  m.cams[0].camera->requestCompleted.connect(&m, &Impl::on_front);
  m.cams[1].camera->requestCompleted.connect(&m, &Impl::on_rear);
  m.cams[0].camera->disconnected.connect(&m, &Impl::on_disconnect);
  m.cams[1].camera->disconnected.connect(&m, &Impl::on_disconnect);
  error_.clear();
  return CaptureStatus::ok;
}

CaptureStatus StereoCapture::start() {
  Impl& m = *impl_;
  if (!m.cams[0].stream || !m.cams[1].stream) {
    error_ = "start() before a successful open()";
    return CaptureStatus::not_started;
  }
  const std::int64_t frame_us = static_cast<std::int64_t>(1e6 / m.cfg.fps + 0.5);
  const std::int64_t limits[2] = {frame_us, frame_us};
  m.running = true;
  for (int s = 0; s < 2; ++s) {
    Impl::Cam& c = m.cams[s];
    lc::ControlList controls(lc::controls::controls);
    controls.set(lc::controls::FrameDurationLimits, lc::Span<const std::int64_t, 2>(limits));
    if (c.camera->start(&controls) != 0) {
      error_ = std::string(s ? "rear" : "front") + " camera " + c.camera->id() + ": start failed";
      m.teardown();
      return CaptureStatus::start_failed;
    }
    c.started = true;
    for (const std::unique_ptr<lc::Request>& r : c.requests)
      if (c.camera->queueRequest(r.get()) != 0) {
        error_ = std::string(s ? "rear" : "front") + " camera " + c.camera->id() + ": cannot queue a request";
        m.teardown();
        return CaptureStatus::start_failed;
      }
  }
  return CaptureStatus::ok;
}

CaptureStatus StereoCapture::next(CapturedPair& pair, std::chrono::milliseconds timeout) {
  Impl& m = *impl_;
  if (!m.running) {
    error_ = "capture not started";
    return CaptureStatus::not_started;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    // Pairs and drops decided so far.
    PairEvent e;
    while (m.pairer.next(e)) {
      if (e.kind == PairEvent::drop) {
        auto it = m.by_token.find(e.side == CameraSide::front ? e.front.id : e.rear.id);
        if (it != m.by_token.end()) m.requeue(it->second);
        continue;
      }
      lc::Request* fr = m.by_token.at(e.front.id);
      lc::Request* rr = m.by_token.at(e.rear.id);
      const Mapping& fm = m.cams[0].maps.at(fr->findBuffer(m.cams[0].stream));
      const Mapping& rm = m.cams[1].maps.at(rr->findBuffer(m.cams[1].stream));
      pair.front = {fm.y, m.cams[0].width, m.cams[0].height, m.cams[0].stride};
      pair.rear = {rm.y, m.cams[1].width, m.cams[1].height, m.cams[1].stride};
      pair.front_timestamp_ns = e.front.timestamp_ns;
      pair.rear_timestamp_ns = e.rear.timestamp_ns;
      pair.front_sequence = static_cast<std::uint32_t>(e.front.sequence);
      pair.rear_sequence = static_cast<std::uint32_t>(e.rear.sequence);
      pair.skew_ns = e.skew_ns;
      pair.front_token = e.front.id;
      pair.rear_token = e.rear.id;
      return CaptureStatus::ok;
    }
    std::pair<int, lc::Request*> done{0, nullptr};
    {
      std::unique_lock<std::mutex> lock(m.mutex);
      if (!m.cv.wait_until(lock, deadline, [&] { return !m.completed.empty() || m.disconnected; })) {
        error_ = "no frame pair within " + std::to_string(timeout.count()) + " ms";
        return CaptureStatus::timeout;
      }
      if (m.disconnected) {
        error_ = "a camera was disconnected";
        return CaptureStatus::disconnected;
      }
      done = m.completed.front();
      m.completed.pop_front();
    }
    lc::Request* r = done.second;
    if (r->status() == lc::Request::RequestCancelled) continue;
    const lc::FrameBuffer* b = r->findBuffer(m.cams[done.first].stream);
    TimedFrame f;
    f.id = r->cookie();
    const std::optional<std::int64_t> ts = r->metadata().get(lc::controls::SensorTimestamp);
    f.timestamp_ns = ts ? *ts : static_cast<std::int64_t>(b ? b->metadata().timestamp : 0);
    f.sequence = b ? static_cast<std::int64_t>(b->metadata().sequence) : -1;
    if (b && b->metadata().status != lc::FrameMetadata::FrameSuccess) {
      m.requeue(r);  // an errored frame never reaches the pairing
      continue;
    }
    m.pairer.push(done.first == 0 ? CameraSide::front : CameraSide::rear, f);
  }
}

void StereoCapture::release(const CapturedPair& pair) {
  Impl& m = *impl_;
  for (std::uint64_t t : {pair.front_token, pair.rear_token}) {
    auto it = m.by_token.find(t);
    if (it != m.by_token.end()) m.requeue(it->second);
  }
}

void StereoCapture::stop() {
  if (impl_) impl_->teardown();
}

PairingStats StereoCapture::stats() const { return impl_->pairer.stats(); }
std::string StereoCapture::front_id() const { return impl_->cams[0].camera ? impl_->cams[0].camera->id() : ""; }
std::string StereoCapture::rear_id() const { return impl_->cams[1].camera ? impl_->cams[1].camera->id() : ""; }

}  // namespace beeline::ports
