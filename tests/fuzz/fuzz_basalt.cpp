// The Basalt calibration.json reader on arbitrary text.
#include <cstddef>
#include <cstdint>
#include <string>

#include "calib_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  beeline_fuzz::check_stereo_result(beeline::io::parse_basalt_calibration(text));
  return 0;
}
