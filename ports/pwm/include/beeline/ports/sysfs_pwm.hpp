// Servo outputs on Linux sysfs PWM (/sys/class/pwm), header-only, C++17 and POSIX.
//
// The kernel interface (Documentation/ABI/testing/sysfs-class-pwm):
//   ROOT/pwmchipN/npwm                 number of channels of the chip
//   ROOT/pwmchipN/export, unexport     write a channel number to (un)export it
//   ROOT/pwmchipN/pwmM/period          ns, text
//   ROOT/pwmchipN/pwmM/duty_cycle      ns, text, never above period
//   ROOT/pwmchipN/pwmM/polarity        "normal" or "inversed" (only while disabled)
//   ROOT/pwmchipN/pwmM/enable          0 or 1
// On-chip PWM (Raspberry Pi: dtoverlay=pwm or pwm-2chan) and a PCA9685 HAT
// through its kernel driver (dtoverlay=i2c-pwm-pca9685a) both appear as an
// ordinary pwmchip, so this one class drives both. ROOT is configurable
// (default /sys/class/pwm) so that tests run against a fake tree.
//
// Errors are PwmStatus values (no exceptions, as the core); the object also
// keeps a one-line message naming the file and the system's reason
// (last_error()). Every file is opened for each write without O_CREAT, so a
// missing file is an error and never silently created.
//
// Write order when a channel is opened: duty_cycle 0 first only if the
// channel's current duty cycle exceeds the new period, then period, then the
// neutral duty_cycle, then polarity "normal" if the file exists and says
// otherwise; enable 1 follows with the first command. After that only
// duty_cycle is written, and only when the pulse width changes.
//
// A ServoOutput maps a normalised command in [-1, 1] to a pulse width:
// -1 -> min_us, 0 -> neutral_us, +1 -> max_us (piecewise linear, so an
// asymmetric neutral keeps full travel both ways), negated first when
// `reversed`, then shifted by trim_us and clamped to [min_us, max_us]. Its
// failsafe is the trimmed neutral: on stop(), or when tick(now) sees no
// command for longer than watchdog_us, it writes the neutral pulse and then
// disables the output. After a watchdog failsafe a fresh command re-arms the
// servo (enable 1 again); after stop() it stays off until open() again.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <thread>

namespace beeline::ports {

enum class PwmStatus : unsigned char {
  ok = 0,
  bad_config,         // pulse limits, neutral, trim or period out of range
  chip_missing,       // ROOT/pwmchipN does not exist
  channel_missing,    // channel >= npwm, or the channel did not appear after export
  permission_denied,  // EACCES / EPERM on a sysfs file
  io_error,           // any other failure to read or write a sysfs file
  not_open,           // used before a successful open(), or after stop()
  bad_command         // a NaN command (the servo goes to neutral)
};

constexpr const char* to_string(PwmStatus s) noexcept {
  switch (s) {
    case PwmStatus::ok: return "ok";
    case PwmStatus::bad_config: return "bad servo configuration";
    case PwmStatus::chip_missing: return "PWM chip not found";
    case PwmStatus::channel_missing: return "PWM channel not found";
    case PwmStatus::permission_denied: return "permission denied on a PWM file";
    case PwmStatus::io_error: return "PWM file input/output error";
    case PwmStatus::not_open: return "PWM channel not open";
    case PwmStatus::bad_command: return "command is not a number";
  }
  return "unknown PWM status";
}

// One sysfs write, as it is made (for logging and for tests of the write order).
using PwmWriteObserver = std::function<void(const std::string& path, const std::string& value)>;

namespace pwm_detail {

inline std::string reason(int err) {
  std::string r = std::strerror(err);
  if (err == EACCES || err == EPERM)
    r += " (run as root, or give this user the PWM files: a udev rule, e.g. group gpio on Raspberry Pi OS)";
  return r;
}

inline PwmStatus status_of(int err) {
  return (err == EACCES || err == EPERM) ? PwmStatus::permission_denied : PwmStatus::io_error;
}

inline bool is_dir(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

inline bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

// Writes `value` to an existing file (no O_CREAT). 0 or errno.
inline int write_text(const std::string& path, const std::string& value) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) return errno;
  const char* p = value.data();
  std::size_t left = value.size();
  int err = 0;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 && err == 0) err = errno;
  return err;
}

// Reads a small text file, trailing whitespace removed. 0 or errno.
inline int read_text(const std::string& path, std::string& out) {
  out.clear();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  char buf[256];
  int err = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
    if (out.size() > 4096) break;
  }
  ::close(fd);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ' || out.back() == '\r' || out.back() == '\t'))
    out.pop_back();
  return err;
}

inline bool parse_u64(const std::string& s, std::uint64_t& v) {
  if (s.empty() || s.size() > 19) return false;
  v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return true;
}

}  // namespace pwm_detail

// One exported PWM channel.
class SysfsPwmChannel {
 public:
  struct Options {
    std::string root = "/sys/class/pwm";
    int chip = 0;
    int channel = 0;
    // How long to wait for pwmM/ to appear after export (udev may also still
    // be changing its permissions), polled every 5 ms.
    std::chrono::milliseconds export_timeout{1000};
    PwmWriteObserver on_write;  // optional
  };

  SysfsPwmChannel() = default;
  SysfsPwmChannel(const SysfsPwmChannel&) = delete;
  SysfsPwmChannel& operator=(const SysfsPwmChannel&) = delete;

  // Exports the channel if needed and sets its period and an initial duty
  // cycle (not enabled). duty_ns <= period_ns.
  PwmStatus open(const Options& o, std::uint64_t period_ns, std::uint64_t duty_ns) {
    open_ = false;
    enabled_known_ = false;
    opt_ = o;
    if (period_ns == 0 || duty_ns > period_ns) return fail(PwmStatus::bad_config, "duty cycle above the period");
    chip_dir_ = o.root + "/pwmchip" + std::to_string(o.chip);
    dir_ = chip_dir_ + "/pwm" + std::to_string(o.channel);
    if (o.chip < 0 || o.channel < 0) return fail(PwmStatus::bad_config, "chip and channel must be >= 0");
    if (!pwm_detail::is_dir(chip_dir_))
      return fail(PwmStatus::chip_missing,
                  chip_dir_ + " not found: no such PWM chip (enable it, e.g. dtoverlay=pwm-2chan for the on-chip "
                              "PWM or dtoverlay=i2c-pwm-pca9685a for a PCA9685 HAT; check the root " + o.root + ")");
    std::string npwm_text;
    if (int e = pwm_detail::read_text(chip_dir_ + "/npwm", npwm_text); e != 0)
      return fail(pwm_detail::status_of(e), "cannot read " + chip_dir_ + "/npwm: " + pwm_detail::reason(e));
    std::uint64_t npwm = 0;
    if (!pwm_detail::parse_u64(npwm_text, npwm))
      return fail(PwmStatus::io_error, chip_dir_ + "/npwm: not a channel count: '" + npwm_text + "'");
    if (static_cast<std::uint64_t>(o.channel) >= npwm)
      return fail(PwmStatus::channel_missing, "PWM channel " + std::to_string(o.channel) + " not found: " + chip_dir_ +
                                                  " has " + std::to_string(npwm) + " channel(s)");
    if (!pwm_detail::is_dir(dir_)) {
      if (PwmStatus s = write(chip_dir_ + "/export", std::to_string(o.channel)); s != PwmStatus::ok) return s;
      exported_by_us_ = true;
      const auto deadline = std::chrono::steady_clock::now() + o.export_timeout;
      while (!pwm_detail::exists(dir_ + "/duty_cycle")) {
        if (std::chrono::steady_clock::now() >= deadline)
          return fail(PwmStatus::channel_missing,
                      dir_ + " did not appear after writing " + std::to_string(o.channel) + " to " + chip_dir_ + "/export");
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    // duty_cycle may never exceed the period: lower it first if a previous
    // user left it above the new period.
    std::string cur;
    std::uint64_t cur_duty = 0;
    if (pwm_detail::read_text(dir_ + "/duty_cycle", cur) == 0 && pwm_detail::parse_u64(cur, cur_duty) &&
        cur_duty > period_ns) {
      if (PwmStatus s = write(dir_ + "/duty_cycle", "0"); s != PwmStatus::ok) return s;
    }
    if (PwmStatus s = write(dir_ + "/period", std::to_string(period_ns)); s != PwmStatus::ok) return s;
    if (PwmStatus s = write(dir_ + "/duty_cycle", std::to_string(duty_ns)); s != PwmStatus::ok) return s;
    std::string pol;
    if (pwm_detail::exists(dir_ + "/polarity") && pwm_detail::read_text(dir_ + "/polarity", pol) == 0 && pol != "normal") {
      if (PwmStatus s = write(dir_ + "/enable", "0"); s != PwmStatus::ok) return s;
      enabled_known_ = true;
      enabled_ = false;
      if (PwmStatus s = write(dir_ + "/polarity", "normal"); s != PwmStatus::ok) return s;
    }
    period_ns_ = period_ns;
    duty_ns_ = duty_ns;
    open_ = true;
    error_.clear();
    return PwmStatus::ok;
  }

  // Writes duty_cycle only when it changes.
  PwmStatus set_duty(std::uint64_t duty_ns) {
    if (!open_) return fail(PwmStatus::not_open, "PWM channel not open");
    if (duty_ns > period_ns_) return fail(PwmStatus::bad_config, "duty cycle above the period");
    if (duty_ns == duty_ns_) return PwmStatus::ok;
    if (PwmStatus s = write(dir_ + "/duty_cycle", std::to_string(duty_ns)); s != PwmStatus::ok) return s;
    duty_ns_ = duty_ns;
    return PwmStatus::ok;
  }

  // Writes enable only when it changes (the first call always writes).
  PwmStatus enable(bool on) {
    if (!open_) return fail(PwmStatus::not_open, "PWM channel not open");
    if (enabled_known_ && enabled_ == on) return PwmStatus::ok;
    if (PwmStatus s = write(dir_ + "/enable", on ? "1" : "0"); s != PwmStatus::ok) return s;
    enabled_known_ = true;
    enabled_ = on;
    return PwmStatus::ok;
  }

  // Disables the output; unexports the channel if open() exported it.
  PwmStatus close() {
    if (!open_) return PwmStatus::ok;
    PwmStatus s = enable(false);
    if (exported_by_us_) {
      const PwmStatus u = write(chip_dir_ + "/unexport", std::to_string(opt_.channel));
      if (s == PwmStatus::ok) s = u;
      exported_by_us_ = false;
    }
    open_ = false;
    return s;
  }

  bool is_open() const noexcept { return open_; }
  bool enabled() const noexcept { return enabled_known_ && enabled_; }
  std::uint64_t duty_ns() const noexcept { return duty_ns_; }
  std::uint64_t period_ns() const noexcept { return period_ns_; }
  const std::string& dir() const noexcept { return dir_; }
  const std::string& last_error() const noexcept { return error_; }

 private:
  PwmStatus write(const std::string& path, const std::string& value) {
    if (opt_.on_write) opt_.on_write(path, value);
    if (int e = pwm_detail::write_text(path, value); e != 0) {
      if (e == ENOENT) return fail(PwmStatus::channel_missing, "cannot write " + path + ": no such file");
      return fail(pwm_detail::status_of(e), "cannot write '" + value + "' to " + path + ": " + pwm_detail::reason(e));
    }
    return PwmStatus::ok;
  }
  PwmStatus fail(PwmStatus s, std::string message) {
    error_ = std::move(message);
    return s;
  }

  Options opt_;
  std::string chip_dir_, dir_, error_;
  std::uint64_t period_ns_ = 0, duty_ns_ = 0;
  bool open_ = false, exported_by_us_ = false, enabled_known_ = false, enabled_ = false;
};

struct ServoConfig {
  std::string name = "servo";  // for messages and logs
  int chip = 0;
  int channel = 0;
  int min_us = 1000;
  int max_us = 2000;
  int neutral_us = 1500;
  int trim_us = 0;        // added to every pulse, neutral included
  bool reversed = false;  // negate the command
  int period_us = 20000;  // 50 Hz
  std::int64_t watchdog_us = 200000;  // failsafe when no command for this long; <= 0: no watchdog
};

// "" when valid, else what is wrong.
inline std::string check_servo_config(const ServoConfig& c) {
  const std::string n = c.name + ": ";
  if (c.period_us <= 0 || c.period_us > 1000000) return n + "period_us must be 1 to 1000000";
  if (c.min_us <= 0) return n + "min_us must be positive";
  if (!(c.min_us < c.max_us)) return n + "min_us must be below max_us";
  if (c.max_us >= c.period_us) return n + "max_us must be below the period";
  if (c.neutral_us < c.min_us || c.neutral_us > c.max_us) return n + "neutral_us must be within [min_us, max_us]";
  if (c.neutral_us + c.trim_us < c.min_us || c.neutral_us + c.trim_us > c.max_us)
    return n + "neutral_us + trim_us must be within [min_us, max_us]";
  return "";
}

// Pulse width (us, may be fractional) for a command in [-1, 1]; NaN -> trimmed neutral.
inline double servo_pulse_us(const ServoConfig& c, double command) {
  const double neutral = static_cast<double>(c.neutral_us + c.trim_us);
  if (std::isnan(command)) return neutral;
  double v = command < -1.0 ? -1.0 : (command > 1.0 ? 1.0 : command);
  if (c.reversed) v = -v;
  double p = static_cast<double>(c.neutral_us) +
             (v >= 0.0 ? v * static_cast<double>(c.max_us - c.neutral_us) : v * static_cast<double>(c.neutral_us - c.min_us)) +
             static_cast<double>(c.trim_us);
  if (p < c.min_us) p = c.min_us;
  if (p > c.max_us) p = c.max_us;
  return p;
}

class ServoOutput {
 public:
  using Micros = std::chrono::microseconds;  // a monotonic time of the caller's choosing
  enum class State : unsigned char { closed, neutral, active, failsafe, stopped };

  // Opens the channel at the trimmed neutral pulse (not yet enabled).
  PwmStatus open(const ServoConfig& c, const std::string& root = "/sys/class/pwm", PwmWriteObserver on_write = {},
                 std::chrono::milliseconds export_timeout = std::chrono::milliseconds(1000)) {
    state_ = State::closed;
    cfg_ = c;
    if (std::string e = check_servo_config(c); !e.empty()) {
      error_ = e;
      return PwmStatus::bad_config;
    }
    SysfsPwmChannel::Options o;
    o.root = root;
    o.chip = c.chip;
    o.channel = c.channel;
    o.export_timeout = export_timeout;
    o.on_write = std::move(on_write);
    const PwmStatus s = ch_.open(o, ns(c.period_us), ns(neutral_us()));
    if (s != PwmStatus::ok) {
      error_ = c.name + ": " + ch_.last_error();
      return s;
    }
    state_ = State::neutral;
    error_.clear();
    return PwmStatus::ok;
  }

  // A command in [-1, 1] at time now: writes the pulse if it changed and
  // enables the output (first command, or after a watchdog failsafe). NaN:
  // the neutral pulse, and bad_command.
  PwmStatus command(double value, Micros now) {
    if (state_ == State::closed || state_ == State::stopped) {
      error_ = cfg_.name + ": not open";
      return PwmStatus::not_open;
    }
    last_command_ = now;
    have_command_ = true;
    const std::uint64_t duty = ns_rounded(servo_pulse_us(cfg_, value));
    if (PwmStatus s = ch_.set_duty(duty); s != PwmStatus::ok) return channel_error(s);
    if (PwmStatus s = ch_.enable(true); s != PwmStatus::ok) return channel_error(s);
    state_ = State::active;
    if (std::isnan(value)) {
      error_ = cfg_.name + ": command is NaN, neutral pulse written";
      return PwmStatus::bad_command;
    }
    return PwmStatus::ok;
  }

  // The watchdog: call it often (every frame and on every timeout). When
  // active and the last command is older than watchdog_us: neutral, then
  // disabled. Returns the status of those writes (ok when nothing to do).
  PwmStatus tick(Micros now) {
    if (state_ != State::active || cfg_.watchdog_us <= 0 || !have_command_) return PwmStatus::ok;
    if ((now - last_command_).count() <= cfg_.watchdog_us) return PwmStatus::ok;
    ++watchdog_trips_;
    const PwmStatus s = to_neutral_and_disable();
    state_ = State::failsafe;
    return s;
  }

  // Neutral, then disabled; the channel is then released (unexported if
  // open() exported it). Further commands return not_open.
  PwmStatus stop() {
    if (state_ == State::closed || state_ == State::stopped) return PwmStatus::ok;
    PwmStatus s = to_neutral_and_disable();
    const PwmStatus c = ch_.close();
    if (s == PwmStatus::ok && c != PwmStatus::ok) s = channel_error(c);
    state_ = State::stopped;
    return s;
  }

  ~ServoOutput() { stop(); }

  State state() const noexcept { return state_; }
  double neutral_us() const noexcept { return static_cast<double>(cfg_.neutral_us + cfg_.trim_us); }
  std::uint64_t duty_ns() const noexcept { return ch_.duty_ns(); }
  bool enabled() const noexcept { return ch_.enabled(); }
  long watchdog_trips() const noexcept { return watchdog_trips_; }
  const ServoConfig& config() const noexcept { return cfg_; }
  const std::string& last_error() const noexcept { return error_; }

 private:
  static std::uint64_t ns(double us) { return ns_rounded(us); }
  static std::uint64_t ns_rounded(double us) { return static_cast<std::uint64_t>(std::llround(us * 1000.0)); }
  PwmStatus to_neutral_and_disable() {
    PwmStatus s = ch_.set_duty(ns(neutral_us()));
    const PwmStatus d = ch_.enable(false);  // disable even when the neutral write failed
    if (s == PwmStatus::ok) s = d;
    if (s != PwmStatus::ok) return channel_error(s);
    return s;
  }
  PwmStatus channel_error(PwmStatus s) {
    error_ = cfg_.name + ": " + ch_.last_error();
    return s;
  }

  ServoConfig cfg_;
  SysfsPwmChannel ch_;
  State state_ = State::closed;
  Micros last_command_{0};
  bool have_command_ = false;
  long watchdog_trips_ = 0;
  std::string error_;
};

}  // namespace beeline::ports
