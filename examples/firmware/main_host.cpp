// The host twin of the firmware: the same frame_core.hpp, built for the
// desktop with the scalar backend and -ffp-contract=off, reading the frames
// file with stdio and writing the same result lines.
//
//   beeline_fw_host_ref FRAMES RESULTS [MAX]
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "frame_core.hpp"

namespace {
std::uint8_t raw_front[beeline_fw::raw_bytes];
std::uint8_t raw_rear[beeline_fw::raw_bytes];
beeline_fw::Line line;

int fail(const char* what) {
  std::fprintf(stderr, "beeline firmware (host): %s\n", what);
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return fail("usage: FRAMES RESULTS [MAX]");
  const long max_frames = argc > 3 ? std::strtol(argv[3], nullptr, 10) : 0x7FFFFFFFL;
  std::FILE* in = std::fopen(argv[1], "rb");
  if (in == nullptr) return fail("cannot open the frames file");
  beeline_fw::FramesHeader h{};
  if (std::fread(&h, sizeof h, 1, in) != 1 || h.magic[0] != 'B' || h.magic[1] != 'L' || h.magic[2] != 'F' ||
      h.magic[3] != 'R')
    return fail("not a frames file");
  if (h.width != static_cast<std::uint32_t>(beeline_fw::raw_w) || h.height != static_cast<std::uint32_t>(beeline_fw::raw_h))
    return fail("the frames are not the tables' raw size");
  if (beeline::Status s = beeline_fw::configure(); s != beeline::Status::ok) return fail(beeline::to_string(s));
  std::FILE* out = std::fopen(argv[2], "wb");
  if (out == nullptr) return fail("cannot open the results file");
  int done = 0;
  for (std::uint32_t i = 0; i < h.count && static_cast<long>(i) < max_frames; ++i) {
    if (std::fread(raw_front, 1, sizeof raw_front, in) != sizeof raw_front ||
        std::fread(raw_rear, 1, sizeof raw_rear, in) != sizeof raw_rear)
      return fail("short frames file");
    const beeline_fw::FrameResult r = beeline_fw::process_frame(raw_front, raw_rear, static_cast<int>(i));
    beeline_fw::format_result(static_cast<int>(i), r, line);
    if (std::fwrite(line.c_str(), 1, line.size(), out) != line.size()) return fail("cannot write the results");
    std::fputs(line.c_str(), stdout);
    ++done;
  }
  std::fclose(in);
  if (std::fclose(out) != 0) return fail("cannot write the results");
  std::printf("beeline firmware (host): %d frames\n", done);
  return 0;
}
