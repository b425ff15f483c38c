// Checks the PFM files the CLI writes, with its own reader (not io/pfm.hpp),
// so that the CLI's output is held to the format, not to our reading of it.
//
//   pfm_check truth FILE W H S AXIS
//       exact header "Pf\n<W> <H>\n-1\n", W*H*4 bytes of data, and the
//       synth-pair truth: S, NaN where the match leaves the second image
//       (axis y: rows k + S > H - 1, at the image BOTTOM, i.e. first in the
//       file; axis x: columns x - S < 0). Being asymmetric, this checks the
//       bottom-to-top row order.
//   pfm_check disparity FILE W H S MAX_MEAN_ABS MIN_VALID
//       the same header and size, and over the valid (finite) pixels a mean
//       |d - S| below MAX_MEAN_ABS and a valid fraction of at least MIN_VALID.
// Exit status 0 when every check passes, 1 otherwise, with the reason.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

int fail(const std::string& why) {
  std::fprintf(stderr, "pfm_check: %s\n", why.c_str());
  return 1;
}

bool load(const char* path, int w, int h, std::vector<float>& top_first, std::string& why) {
  std::FILE* f = std::fopen(path, "rb");
  if (!f) return why = std::string(path) + ": cannot open", false;
  std::string bytes;
  char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.append(buf, n);
  std::fclose(f);
  const std::string header = "Pf\n" + std::to_string(w) + " " + std::to_string(h) + "\n-1\n";
  if (bytes.compare(0, header.size(), header) != 0) return why = "header is not exactly " + header, false;
  const std::size_t expected = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4u;
  if (bytes.size() - header.size() != expected) {
    return why = "data is " + std::to_string(bytes.size() - header.size()) + " bytes, expected " +
                 std::to_string(expected), false;
  }
  top_first.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0f);
  std::size_t pos = header.size();
  for (int row = 0; row < h; ++row) {  // file row 0 is the image's bottom row
    const int y = h - 1 - row;
    for (int x = 0; x < w; ++x, pos += 4) {
      std::uint32_t b = 0;
      for (int k = 0; k < 4; ++k) b |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[pos + static_cast<std::size_t>(k)])) << (8 * k);
      std::memcpy(&top_first[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)], &b, 4);
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) return fail("usage: see the comment at the top of pfm_check.cpp");
  const std::string mode = argv[1];
  const int w = std::atoi(argv[3]), h = std::atoi(argv[4]);
  const double s = std::atof(argv[5]);
  std::vector<float> px;
  std::string why;
  if (!load(argv[2], w, h, px, why)) return fail(why);
  auto at = [&](int x, int y) { return px[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)]; };

  if (mode == "truth") {
    const bool ya = std::string(argv[6]) == "y";
    std::size_t nan_count = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const bool inside = ya ? y + s <= h - 1 : x - s >= 0;
        const float v = at(x, y);
        if (inside ? v != static_cast<float>(s) : !std::isnan(v)) {
          return fail("truth at (" + std::to_string(x) + ", " + std::to_string(y) + ") is " + std::to_string(v));
        }
        nan_count += inside ? 0u : 1u;
      }
    }
    if (nan_count == 0) return fail("no NaN border: the row order would go unchecked");
    std::printf("pfm_check: truth %dx%d ok, %zu NaN\n", w, h, nan_count);
    return 0;
  }
  if (mode == "disparity") {
    if (argc < 8) return fail("disparity needs MAX_MEAN_ABS MIN_VALID");
    const double max_mean = std::atof(argv[6]), min_valid = std::atof(argv[7]);
    double sum = 0.0;
    std::size_t n = 0;
    for (float v : px) {
      if (!std::isfinite(v)) continue;
      sum += std::fabs(static_cast<double>(v) - s);
      ++n;
    }
    const double valid = static_cast<double>(n) / static_cast<double>(px.size());
    const double mean = n ? sum / static_cast<double>(n) : 1e9;
    std::printf("pfm_check: disparity %dx%d, valid %.3f, mean |d - %g| = %.4f px\n", w, h, valid, s, mean);
    if (valid < min_valid) return fail("valid fraction " + std::to_string(valid) + " below " + argv[7]);
    if (!(mean < max_mean)) return fail("mean error " + std::to_string(mean) + " not below " + argv[6]);
    return 0;
  }
  return fail("unknown mode " + mode);
}
