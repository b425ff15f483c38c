// Helpers shared by the libFuzzer harnesses (tests/fuzz/README in run.sh).
//
// Readers that take a path get their input through an anonymous in-memory
// file (memfd_create, opened as /proc/self/fd/N): nothing is written to
// disk. The one harness that writes files (the PFM writer) does so in a
// private temporary folder, removed at exit.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace beeline_fuzz {

// Traps with a message: libFuzzer reports it as a crash and saves the input.
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "fuzz check failed: %s\n", what);
  std::abort();
}
#define BEELINE_FUZZ_CHECK(cond)                          \
  do {                                                    \
    if (!(cond)) ::beeline_fuzz::fail(#cond " (" __FILE__ ")"); \
  } while (0)

// The bytes as an anonymous file; path() names it while the object lives.
class MemFile {
 public:
  MemFile(const std::uint8_t* data, std::size_t size) {
    fd_ = memfd_create("beeline-fuzz", 0);
    if (fd_ < 0) fail("memfd_create");
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = write(fd_, data + done, size - done);
      if (n <= 0) fail("write to memfd");
      done += static_cast<std::size_t>(n);
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemFile() { close(fd_); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

// A private temporary folder for this process, removed at exit (the name is
// kept in a never-destroyed string, so the exit handler can still read it).
inline const std::string& temp_dir() {
  static const std::string* dir = [] {
    std::string tmpl = (std::filesystem::temp_directory_path() / "beeline-fuzz-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) fail("mkdtemp");
    auto* d = new std::string(tmpl);  // NOLINT: lives to the end of the process
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(*dir, ec);
    });
    return d;
  }();
  return *dir;
}

}  // namespace beeline_fuzz
