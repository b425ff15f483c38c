// ARM semihosting (the "Semihosting for AArch32 and AArch64" specification):
// the few SYS_* calls the firmware needs, as BKPT 0xAB traps that a debugger
// or QEMU (-semihosting) serves. No newlib stdio, so nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>

namespace beeline_fw::semihosting {

enum Op : int {
  sys_open = 0x01,
  sys_close = 0x02,
  sys_write0 = 0x04,
  sys_write = 0x05,
  sys_read = 0x06,
  sys_flen = 0x0C,
  sys_get_cmdline = 0x15,
  sys_exit = 0x18,
  sys_exit_extended = 0x20,
};

inline int call(int op, const void* arg) noexcept {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

constexpr int mode_read_binary = 1;   // "rb"
constexpr int mode_write_binary = 5;  // "wb"

inline std::size_t length(const char* s) noexcept {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

// A host file handle, or -1.
inline int open(const char* path, int mode) noexcept {
  const std::uintptr_t block[3] = {reinterpret_cast<std::uintptr_t>(path), static_cast<std::uintptr_t>(mode),
                                   length(path)};
  return call(sys_open, block);
}
inline void close(int handle) noexcept {
  const std::uintptr_t block[1] = {static_cast<std::uintptr_t>(handle)};
  (void)call(sys_close, block);
}
// True if all n bytes were read.
inline bool read(int handle, void* buf, std::size_t n) noexcept {
  const std::uintptr_t block[3] = {static_cast<std::uintptr_t>(handle), reinterpret_cast<std::uintptr_t>(buf), n};
  return call(sys_read, block) == 0;
}
inline bool write(int handle, const void* buf, std::size_t n) noexcept {
  const std::uintptr_t block[3] = {static_cast<std::uintptr_t>(handle), reinterpret_cast<std::uintptr_t>(buf), n};
  return call(sys_write, block) == 0;
}
inline void console(const char* s) noexcept { (void)call(sys_write0, s); }
// The command line QEMU passes (-semihosting-config arg=...), NUL-terminated.
inline bool command_line(char* buf, std::size_t n) noexcept {
  std::uintptr_t block[2] = {reinterpret_cast<std::uintptr_t>(buf), n};
  return call(sys_get_cmdline, block) == 0;
}
[[noreturn]] inline void exit(int code) noexcept {
  const std::uintptr_t block[2] = {0x20026u /* ADP_Stopped_ApplicationExit */, static_cast<std::uintptr_t>(code)};
  (void)call(sys_exit_extended, block);
  for (;;) {
  }
}

}  // namespace beeline_fw::semihosting
