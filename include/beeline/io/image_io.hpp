// 8-bit image files through stb_image and stb_image_write (desktop only).
//
// Link stb: pkg-config module `stb` (Debian's libstb-dev ships the
// implementations in libstb.a, so no translation unit here defines
// STB_IMAGE_IMPLEMENTATION), and put its include folder on the path
// (pkg-config's -I/usr/include/stb).
//
// Reading: PNG, binary PGM (P5) and PPM (P6), and whatever else stb_image
// reads (JPEG, BMP, TGA...), always as 8-bit grey. 16-bit PNG keeps its
// high byte; 16-bit PNM does not: stb v2.27 reads its samples in the host's
// byte order, so a little-endian host keeps each sample's low byte (use PNG
// for 16-bit frames). A PNM maxval below 255 is not rescaled (stb returns the
// stored values), and a truncated binary PNM reads without error (stb v2.27
// does not check its length; PNG and JPEG are checked). Colour becomes grey by stb's integer Rec.601 luma,
//     Y = (77 R + 150 G + 29 B) >> 8     (0.301, 0.586, 0.113),
// and an alpha channel is dropped (not composited). ASCII PNM (P2/P3) is not
// read, and an image of more than max_image_pixels is refused from its
// header. Writing: PNG grey or RGB, atomically (a failure leaves no file).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <stb_image.h>
#include <stb_image_write.h>

#include "beeline/core/image.hpp"
#include "beeline/io/atomic_file.hpp"

namespace beeline::io {

// The most pixels load_grey decodes. A larger image is refused from its
// header, before stb decodes it: a 31-byte run-length TGA declaring
// 29806 x 12554 pixels kept stb's decoder busy for seconds (found by
// tests/fuzz). Camera frames are far smaller (1280 x 960 is 1.2 M).
constexpr long long max_image_pixels = 1LL << 25;  // 33.5 M, e.g. 8192 x 4096

struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, stride = width
  std::string error;                 // empty on success
  bool ok() const noexcept { return error.empty(); }
  ImageView<const std::uint8_t> view() const noexcept { return {pixels.data(), width, height}; }
  ImageView<std::uint8_t> view() noexcept { return {pixels.data(), width, height}; }
};

namespace detail {

// stb v2.27 reads a binary PNM's width, height and maxval into an int with
// no overflow check (undefined behaviour, found by tests/fuzz): the header is
// read here first, by stb's rules (whitespace, '#' comments to the end of the
// line), and a number above 2^31 - 1 is refused before stb sees it.
inline bool pnm_header_numbers_fit(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return true;  // stb reports the failure to open
  const int p = std::fgetc(f), t = std::fgetc(f);
  bool fit = true;
  if (p == 'P' && (t == '5' || t == '6')) {
    const auto space = [](int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r'; };
    int c = std::fgetc(f);
    for (int n = 0; n < 3 && fit; ++n) {
      for (;;) {
        while (c != EOF && space(c)) c = std::fgetc(f);
        if (c != '#') break;
        while (c != EOF && c != '\n' && c != '\r') c = std::fgetc(f);
      }
      long long v = 0;
      while (fit && c >= '0' && c <= '9') {
        v = v * 10 + (c - '0');
        fit = v <= 2147483647LL;
        c = std::fgetc(f);
      }
    }
  }
  std::fclose(f);
  return fit;
}

// True for a binary colour PNM (P6) of more than 8 bits (maxval > 255).
// stb v2.27 converts those to grey through its 8-bit path and then reads
// past the end of its buffer (heap overflow, found by tests/fuzz): they are
// loaded in their own 3 channels and made grey here, by stb's formula.
inline bool is_pnm16_colour(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  char magic[2] = {0, 0};
  const bool p6 = std::fread(magic, 1, 2, f) == 2 && magic[0] == 'P' && magic[1] == '6';
  const bool wide = p6 && std::fseek(f, 0, SEEK_SET) == 0 && stbi_is_16_bit_from_file(f) != 0;
  std::fclose(f);
  return wide;
}

// stb v2.27 copies each PNG IDAT chunk into its buffer with memcpy, and that
// buffer is still a null pointer while only empty IDAT chunks have come
// (memcpy to null: undefined behaviour, found by tests/fuzz). Empty IDAT
// chunks carry nothing: a PNG's bytes are read here without those that come
// before the data (true; stb then decodes them from memory, so the file is
// read once). false for anything else, which stb reads from the file.
inline bool read_png_without_leading_empty_idat(const std::string& path, std::vector<stbi_uc>& out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  static const stbi_uc signature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  stbi_uc buf[4096];
  std::vector<stbi_uc> in;
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) {
    in.insert(in.end(), buf, buf + n);
    if (in.size() >= 8 && !std::equal(signature, signature + 8, in.begin())) break;  // not a PNG: stop reading
  }
  std::fclose(f);
  if (in.size() < 8 || !std::equal(signature, signature + 8, in.begin()) || in.size() > 2147483647u) return false;
  out.assign(in.begin(), in.begin() + 8);
  std::size_t at = 8;
  bool data = false;
  while (in.size() - at >= 12) {
    const std::size_t len = (std::size_t{in[at]} << 24) | (std::size_t{in[at + 1]} << 16) |
                            (std::size_t{in[at + 2]} << 8) | std::size_t{in[at + 3]};
    const bool idat = in[at + 4] == 'I' && in[at + 5] == 'D' && in[at + 6] == 'A' && in[at + 7] == 'T';
    if (len > in.size() - at - 12) break;  // a truncated chunk: stb reports it
    const bool skip = idat && len == 0 && !data;  // an empty IDAT before the data
    if (!skip) {
      data = data || idat;
      out.insert(out.end(), in.begin() + static_cast<std::ptrdiff_t>(at),
                 in.begin() + static_cast<std::ptrdiff_t>(at + 12 + len));
    }
    at += 12 + len;
  }
  out.insert(out.end(), in.begin() + static_cast<std::ptrdiff_t>(at), in.end());
  return true;
}

}  // namespace detail

inline GreyImage load_grey(const std::string& path) {
  GreyImage img;
  int w = 0, h = 0, channels = 0;
  if (!detail::pnm_header_numbers_fit(path)) {
    img.error = path + ": cannot read image (PNM header: a number above 2147483647)";
    return img;
  }
  {
    int iw = 0, ih = 0, ic = 0;
    if (stbi_info(path.c_str(), &iw, &ih, &ic) != 0 &&
        static_cast<long long>(iw) * static_cast<long long>(ih) > max_image_pixels) {
      img.error = path + ": cannot read image (" + std::to_string(iw) + " x " + std::to_string(ih) +
                  " pixels: more than " + std::to_string(max_image_pixels) + ")";
      return img;
    }
  }
  const int want = detail::is_pnm16_colour(path) ? 3 : 1;
  std::vector<stbi_uc> png;
  stbi_uc* data = detail::read_png_without_leading_empty_idat(path, png)
                      ? stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &w, &h, &channels, want)
                      : stbi_load(path.c_str(), &w, &h, &channels, want);
  if (!data) {
    std::string why = stbi_failure_reason() ? stbi_failure_reason() : "unknown reason";
    for (char& c : why)  // one printable line, whatever stb's reason holds
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
    img.error = path + ": cannot read image (" + why + ")";
    return img;
  }
  if (w <= 0 || h <= 0) {  // stb v2.27 returns a buffer for a PNM header whose size reads as 0
    stbi_image_free(data);
    img.error = path + ": cannot read image (zero width or height)";
    return img;
  }
  img.width = w;
  img.height = h;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (want == 3) {  // stb's luma (stbi__compute_y): (77 R + 150 G + 29 B) >> 8
    img.pixels.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      img.pixels[i] = static_cast<std::uint8_t>((77 * data[3 * i] + 150 * data[3 * i + 1] + 29 * data[3 * i + 2]) >> 8);
  } else {
    img.pixels.assign(data, data + n);
  }
  stbi_image_free(data);
  return img;
}

namespace detail {

inline void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* p = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), p, p + size);
}

// PNG bytes of an image of `channels` interleaved 8-bit channels.
inline bool encode_png(const std::uint8_t* pixels, int width, int height, int channels, std::ptrdiff_t stride_bytes,
                       std::vector<std::uint8_t>& out) {
  out.clear();
  if (!pixels || width <= 0 || height <= 0 || stride_bytes < static_cast<std::ptrdiff_t>(width) * channels) {
    return false;
  }
  return stbi_write_png_to_func(append_bytes, &out, width, height, channels, pixels, static_cast<int>(stride_bytes)) !=
         0;
}

inline bool write_png(const std::string& path, const std::uint8_t* pixels, int width, int height, int channels,
                      std::ptrdiff_t stride_bytes, std::string* error) {
  std::vector<std::uint8_t> bytes;
  if (!encode_png(pixels, width, height, channels, stride_bytes, bytes)) {
    if (error) *error = path + ": cannot encode PNG";
    return false;
  }
  return write_file_atomic(path, bytes.data(), bytes.size(), error);
}

}  // namespace detail

// The PNG file's bytes, in memory (to write several outputs only once all are ready).
inline std::vector<std::uint8_t> encode_png_grey(ImageView<const std::uint8_t> img) {
  std::vector<std::uint8_t> bytes;
  detail::encode_png(img.data, img.width, img.height, 1, img.stride, bytes);
  return bytes;
}

[[nodiscard]] inline bool write_png_grey(const std::string& path, ImageView<const std::uint8_t> img,
                                         std::string* error = nullptr) {
  return detail::write_png(path, img.data, img.width, img.height, 1, img.stride, error);
}

// rgb: width * height pixels of 3 bytes (R, G, B), rows 3 * width bytes apart.
[[nodiscard]] inline bool write_png_rgb(const std::string& path, const std::uint8_t* rgb, int width, int height,
                                        std::string* error = nullptr) {
  return detail::write_png(path, rgb, width, height, 3, static_cast<std::ptrdiff_t>(width) * 3, error);
}

}  // namespace beeline::io
