// io::load_grey (stb_image: PGM P5, PPM P6, PNG, ...) on arbitrary bytes, as a
// file (stb tells the formats apart by their content). On success the image
// must be consistent, and a grey PNG of it must decode back to the same pixels.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "beeline/io/image_io.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const beeline_fuzz::MemFile file(data, size);
  const beeline::io::GreyImage img = beeline::io::load_grey(file.path());
  if (!img.ok()) {
    BEELINE_FUZZ_CHECK(img.pixels.empty());
    BEELINE_FUZZ_CHECK(img.error.find('\n') == std::string::npos);
    return 0;
  }
  BEELINE_FUZZ_CHECK(img.width > 0 && img.height > 0);
  BEELINE_FUZZ_CHECK(img.pixels.size() == static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  if (img.pixels.size() <= 1u << 16) {
    const std::vector<std::uint8_t> png = beeline::io::encode_png_grey(img.view());
    BEELINE_FUZZ_CHECK(!png.empty());
    int w = 0, h = 0, n = 0;
    stbi_uc* back = stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &w, &h, &n, 1);
    BEELINE_FUZZ_CHECK(back != nullptr);
    BEELINE_FUZZ_CHECK(w == img.width && h == img.height && n == 1);
    BEELINE_FUZZ_CHECK(std::memcmp(back, img.pixels.data(), img.pixels.size()) == 0);
    stbi_image_free(back);
  }
  return 0;
}
