// beeline-flight's CSV log: one line per time step, each line handed to the
// kernel in one write() as soon as it is complete, so that a crash or a
// SIGKILL of the application loses nothing already logged and never leaves
// a line half written. With sync (the default) each line is also
// fdatasync()ed before the next time step, so that a power loss loses at
// most the line being written; without it, the kernel's write-back decides
// (typically up to 30 s on Linux) for power losses only.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace beeline_flight {

class FlightLog {
 public:
  FlightLog() = default;
  FlightLog(const FlightLog&) = delete;
  FlightLog& operator=(const FlightLog&) = delete;
  ~FlightLog() { close(); }

  // Creates (or truncates) the file and makes its directory entry durable.
  // "" on success, else the error.
  std::string open(const std::string& path, bool sync) {
    close();
    sync_ = sync;
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) return path + ": cannot write the log: " + std::strerror(errno);
    if (sync_) {
      const std::string::size_type slash = path.rfind('/');
      const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
      const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
      }
    }
    path_ = path;
    return "";
  }

  // One complete line (with its '\n'). "" on success, else the error.
  std::string write_line(const std::string& line) {
    if (fd_ < 0) return "log not open";
    const char* p = line.data();
    std::size_t left = line.size();
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        return path_ + ": " + std::strerror(errno);
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    if (sync_ && ::fdatasync(fd_) != 0) return path_ + ": fdatasync: " + std::strerror(errno);
    return "";
  }

  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  bool sync_ = true;
  std::string path_;
};

}  // namespace beeline_flight
