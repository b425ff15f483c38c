// The Cortex-M firmware: loads raw test frames over semihosting, runs
// frame_core.hpp on each pair and writes one result line per frame, to the
// results file and the console. QEMU passes the arguments:
//
//   qemu-system-arm -M mps2-an500 -nographic -semihosting-config enable=on,target=native,arg=fw,arg=FRAMES,arg=RESULTS[,arg=MAX[,arg=STAGE]]
//                   -kernel beeline_fw_m7_ref.elf
//
// FRAMES: a frames file (frame_core.hpp); RESULTS: the output text; MAX: at
// most this many frames (0: none, for the instruction count's baseline);
// STAGE: remap, match, fit, control or all (the default): how far each frame
// goes, for the instruction counts per stage (only `all` writes results).
// Exit status 0 when every frame was read and processed.
#include <cstddef>
#include <cstdint>

#include "frame_core.hpp"
#include "semihosting.hpp"

std::size_t beeline_fw_stack_used() noexcept;

namespace {

namespace sh = beeline_fw::semihosting;

BEELINE_FW_FRAMES_SECTION std::uint8_t raw_front[beeline_fw::raw_bytes];
BEELINE_FW_FRAMES_SECTION std::uint8_t raw_rear[beeline_fw::raw_bytes];
char command[256];
beeline_fw::Line line;

int fail(const char* what) {
  sh::console("beeline firmware: ");
  sh::console(what);
  sh::console("\n");
  return 1;
}

// Splits the command line in place; returns the argument count.
int split(char* s, char** argv, int max) {
  int n = 0;
  while (*s != '\0' && n < max) {
    while (*s == ' ') *s++ = '\0';
    if (*s == '\0') break;
    argv[n++] = s;
    while (*s != '\0' && *s != ' ') ++s;
  }
  return n;
}

long to_long(const char* s) {
  long v = 0;
  for (; *s >= '0' && *s <= '9'; ++s) v = v * 10 + (*s - '0');
  return v;
}

}  // namespace

int beeline_fw_main() {
  if (!sh::command_line(command, sizeof command)) return fail("no command line (-semihosting-config arg=...)");
  char* argv[8] = {};
  const int argc = split(command, argv, 8);
  if (argc < 3) return fail("usage: fw FRAMES RESULTS [MAX]");
  const long max_frames = argc > 3 ? to_long(argv[3]) : 0x7FFFFFFFL;
  beeline_fw::Stage upto = beeline_fw::Stage::all;
  if (argc > 4) {
    const char* names[5] = {"remap", "match", "fit", "control", "all"};
    bool known = false;
    for (int i = 0; i < 5; ++i) {
      const char* a = argv[4];
      const char* b = names[i];
      while (*a != '\0' && *a == *b) ++a, ++b;
      if (*a == '\0' && *b == '\0') upto = static_cast<beeline_fw::Stage>(i + 1), known = true;
    }
    if (!known) return fail("STAGE: remap, match, fit, control or all");
  }

  const int in = sh::open(argv[1], sh::mode_read_binary);
  if (in < 0) return fail("cannot open the frames file");
  beeline_fw::FramesHeader h{};
  if (!sh::read(in, &h, sizeof h) || h.magic[0] != 'B' || h.magic[1] != 'L' || h.magic[2] != 'F' || h.magic[3] != 'R')
    return fail("not a frames file");
  if (h.width != static_cast<std::uint32_t>(beeline_fw::raw_w) || h.height != static_cast<std::uint32_t>(beeline_fw::raw_h))
    return fail("the frames are not the tables' raw size");
  if (beeline::Status s = beeline_fw::configure(); s != beeline::Status::ok) return fail(beeline::to_string(s));
  const int out = sh::open(argv[2], sh::mode_write_binary);
  if (out < 0) return fail("cannot open the results file");

  int done = 0;
  for (std::uint32_t i = 0; i < h.count && static_cast<long>(i) < max_frames; ++i) {
    if (!sh::read(in, raw_front, sizeof raw_front) || !sh::read(in, raw_rear, sizeof raw_rear))
      return fail("short frames file");
    const beeline_fw::FrameResult r = beeline_fw::process_frame(raw_front, raw_rear, static_cast<int>(i), upto);
    ++done;
    if (upto != beeline_fw::Stage::all) continue;
    beeline_fw::format_result(static_cast<int>(i), r, line);
    if (!sh::write(out, line.c_str(), line.size())) return fail("cannot write the results");
    sh::console(line.c_str());
  }
  sh::close(out);
  sh::close(in);
  line.clear();
  line.str("beeline firmware: ").dec(done).str(" frames, stack used ").dec(static_cast<long>(beeline_fw_stack_used()));
  line.str(" bytes\n");
  sh::console(line.c_str());
  return 0;
}
