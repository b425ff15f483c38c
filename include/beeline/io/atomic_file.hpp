// Writing a whole file or nothing (desktop only).
//
// The bytes go to a new temporary file in the destination's folder, which is
// then renamed over the destination: a rename within one file system is
// atomic, so a reader never sees a partial file and a failed write (full
// disk, missing folder, no permission) leaves no output behind.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

namespace beeline::io {

namespace detail {

// Creates a fresh file next to `path` ("wbx" fails if the name exists, so two
// writers never share a temporary file).
inline std::FILE* open_temporary(const std::string& path, std::string& tmp_path) {
  static std::atomic<unsigned> counter{0};
  const auto tick = static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count());
  for (int attempt = 0; attempt < 16; ++attempt) {
    tmp_path = path + ".tmp" + std::to_string(tick % 1000000007ull) + "-" + std::to_string(++counter);
    if (std::FILE* f = std::fopen(tmp_path.c_str(), "wbx")) return f;
  }
  return nullptr;
}

}  // namespace detail

// The two halves of an atomic write, for callers that write several files
// and want none of them replaced unless all could be written: stage every
// file first, then commit them all.

// Writes the bytes to a new temporary file beside path and names it in tmp.
// On failure, returns false, sets *error (if given) and leaves no file.
[[nodiscard]] inline bool stage_file(const std::string& path, const void* data, std::size_t size, std::string& tmp,
                                     std::string* error = nullptr) {
  std::FILE* f = detail::open_temporary(path, tmp);
  if (!f) {
    if (error) *error = path + ": cannot create a file in its folder";
    return false;
  }
  const bool written = size == 0 || std::fwrite(data, 1, size, f) == size;
  const bool closed = std::fclose(f) == 0;  // fclose flushes: a full disk shows here
  if (!written || !closed) {
    std::remove(tmp.c_str());
    if (error) *error = path + ": write failed";
    return false;
  }
  return true;
}

// Renames a staged file over path (std::filesystem::rename replaces an
// existing destination on every platform). On failure, removes tmp.
[[nodiscard]] inline bool commit_file(const std::string& tmp, const std::string& path, std::string* error = nullptr) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    if (error) *error = path + ": cannot rename the temporary file: " + ec.message();
    return false;
  }
  return true;
}

// Writes size bytes to path atomically. On failure returns false, sets
// *error (if given) to a one-line reason and leaves no file behind.
[[nodiscard]] inline bool write_file_atomic(const std::string& path, const void* data, std::size_t size,
                                            std::string* error = nullptr) {
  std::string tmp;
  return stage_file(path, data, size, tmp, error) && commit_file(tmp, path, error);
}

}  // namespace beeline::io
