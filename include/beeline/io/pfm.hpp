// Portable Float Map (PFM), grey only (desktop only).
//
// The format: the ASCII header "Pf\n<W> <H>\n<scale>\n", then W * H 32-bit
// floats, rows from the BOTTOM of the image to the top; a negative scale
// means little-endian data. The writer always writes "Pf\n<W> <H>\n-1\n" and
// little-endian floats (whatever the host order); the reader accepts either
// byte order. NaN marks an invalid pixel (Middlebury uses +inf; both read
// back as they are). In memory, images are row-major from the top row.
#pragma once

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "beeline/core/image.hpp"
#include "beeline/io/atomic_file.hpp"

namespace beeline::io {

struct PfmImage {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;  // row-major, top row first
  std::string error;          // empty on success
  bool ok() const noexcept { return error.empty(); }
  float at(int x, int y) const noexcept {
    return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
  }
};

// The file's bytes for a width x height image of rows `stride` floats apart.
inline std::vector<std::uint8_t> encode_pfm(ImageView<const float> img) {
  const std::string header = "Pf\n" + std::to_string(img.width) + " " + std::to_string(img.height) + "\n-1\n";
  std::vector<std::uint8_t> out(header.begin(), header.end());
  out.reserve(header.size() + static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 4u);
  for (int y = img.height - 1; y >= 0; --y) {
    const float* row = img.row(y);
    for (int x = 0; x < img.width; ++x) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, &row[x], sizeof bits);
      for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
    }
  }
  return out;
}

// Writes img atomically (see write_file_atomic): on failure, no file.
[[nodiscard]] inline bool write_pfm(const std::string& path, ImageView<const float> img,
                                    std::string* error = nullptr) {
  if (check_view(img) != Status::ok) {
    if (error) *error = path + ": " + to_string(check_view(img));
    return false;
  }
  const std::vector<std::uint8_t> bytes = encode_pfm(img);
  return write_file_atomic(path, bytes.data(), bytes.size(), error);
}

[[nodiscard]] inline bool write_pfm(const std::string& path, int width, int height, const float* pixels,
                                    std::string* error = nullptr) {
  return write_pfm(path, ImageView<const float>(pixels, width, height), error);
}

namespace detail {

// Reads a whole file; false if it cannot be opened or read.
inline bool read_whole_file(const std::string& path, std::vector<std::uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  bytes.clear();
  std::uint8_t buf[65536];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
  const bool good = std::ferror(f) == 0;
  std::fclose(f);
  return good;
}

// One whitespace-delimited header token starting at pos; pos ends on the
// whitespace character that follows it.
inline std::string header_token(const std::vector<std::uint8_t>& b, std::size_t& pos) {
  while (pos < b.size() && std::isspace(b[pos])) ++pos;
  std::string t;
  while (pos < b.size() && !std::isspace(b[pos]) && t.size() < 32) t.push_back(static_cast<char>(b[pos++]));
  return t;
}

inline bool parse_int(const std::string& s, int& v) {
  if (s.empty() || s.size() > 9) return false;
  v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  return true;
}

}  // namespace detail

inline PfmImage read_pfm(const std::string& path) {
  PfmImage img;
  auto fail = [&](const std::string& why) {
    img = PfmImage{};
    img.error = path + ": " + why;
    return img;
  };
  std::vector<std::uint8_t> b;
  if (!detail::read_whole_file(path, b)) return fail("cannot read the file");
  std::size_t pos = 0;
  const std::string magic = detail::header_token(b, pos);
  if (magic == "PF") return fail("colour PFM (PF) is not supported, only grey (Pf)");
  if (magic != "Pf") return fail("not a PFM file");
  int w = 0, h = 0;
  if (!detail::parse_int(detail::header_token(b, pos), w) || !detail::parse_int(detail::header_token(b, pos), h) ||
      w <= 0 || h <= 0) {
    return fail("bad PFM size");
  }
  const std::string scale_token = detail::header_token(b, pos);
  char* end = nullptr;
  const double scale = std::strtod(scale_token.c_str(), &end);
  if (scale_token.empty() || *end != '\0' || scale == 0.0) return fail("bad PFM scale");
  // Exactly one whitespace character separates the header from the data.
  if (pos >= b.size() || !std::isspace(b[pos])) return fail("truncated PFM header");
  ++pos;
  const std::size_t count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (b.size() - pos != count * 4u) {
    return fail("PFM data is " + std::to_string(b.size() - pos) + " bytes, expected " + std::to_string(count * 4u));
  }
  const bool little = scale < 0.0;
  img.width = w;
  img.height = h;
  img.pixels.resize(count);
  for (int y = h - 1; y >= 0; --y) {  // file rows run bottom to top
    for (int x = 0; x < w; ++x, pos += 4) {
      std::uint32_t bits = 0;
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t byte = b[pos + static_cast<std::size_t>(little ? k : 3 - k)];
        bits |= byte << (8 * k);
      }
      std::memcpy(&img.pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)],
                  &bits, sizeof bits);
    }
  }
  return img;
}

}  // namespace beeline::io
