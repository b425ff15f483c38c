// io::read_pfm on arbitrary bytes; what it reads must survive a round trip:
// encode_pfm -> read_pfm gives the same size and the same bits (NaN payloads
// included), and write_pfm (atomic, into a private temporary folder) writes
// exactly encode_pfm's bytes.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "beeline/io/pfm.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const beeline_fuzz::MemFile file(data, size);
  const beeline::io::PfmImage img = beeline::io::read_pfm(file.path());
  if (!img.ok()) {
    BEELINE_FUZZ_CHECK(img.pixels.empty() && img.width == 0 && img.height == 0);
    BEELINE_FUZZ_CHECK(img.error.find('\n') == std::string::npos);
    return 0;
  }
  BEELINE_FUZZ_CHECK(img.width > 0 && img.height > 0);
  BEELINE_FUZZ_CHECK(img.pixels.size() == static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  const beeline::ImageView<const float> view(img.pixels.data(), img.width, img.height);
  const std::vector<std::uint8_t> bytes = beeline::io::encode_pfm(view);
  const beeline_fuzz::MemFile again(bytes.data(), bytes.size());
  const beeline::io::PfmImage back = beeline::io::read_pfm(again.path());
  BEELINE_FUZZ_CHECK(back.ok());
  BEELINE_FUZZ_CHECK(back.width == img.width && back.height == img.height);
  BEELINE_FUZZ_CHECK(std::memcmp(back.pixels.data(), img.pixels.data(), img.pixels.size() * sizeof(float)) == 0);
  // The writer, on one input in 16 (it touches the disk).
  if (size % 16 == 0) {
    const std::string path = beeline_fuzz::temp_dir() + "/out.pfm";
    std::string error;
    BEELINE_FUZZ_CHECK(beeline::io::write_pfm(path, view, &error));
    std::vector<std::uint8_t> written;
    BEELINE_FUZZ_CHECK(beeline::io::detail::read_whole_file(path, written));
    BEELINE_FUZZ_CHECK(written == bytes);
    std::remove(path.c_str());
  }
  return 0;
}
