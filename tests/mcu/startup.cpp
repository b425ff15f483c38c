// Start-up of the unit-test image on QEMU's MPS2 boards (tests/mcu): the
// vector table, then at reset the FPU enabled, .bss zeroed, newlib's
// semihosted stdio set up (librdimon), the static constructors (GoogleTest
// registers its tests there), main() with the arguments QEMU passes
// (-semihosting-config arg=...), and its status handed back to the host.
// Unlike the firmware (examples/firmware), the tests use newlib in full:
// its heap, stdio and the C++ runtime with exceptions, which GoogleTest needs.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>

extern "C" {
extern std::uint32_t __bss_start[], __bss_end[], __StackTop[];
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
void initialise_monitor_handles();
[[noreturn]] void Reset_Handler();
[[noreturn]] void Fault_Handler();
}
// main() itself (gtest_main.cc): C++ code may not call main, so it is
// reached through another name bound to the same symbol.
extern "C" int beeline_tests_main(int argc, char** argv) __asm__("main");

namespace {

int semihost(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// SYS_EXIT_EXTENDED: SYS_EXIT on AArch32 carries no status.
[[noreturn]] void semihost_exit(int code) {
  const std::uintptr_t block[2] = {0x20026u /* ADP_Stopped_ApplicationExit */, static_cast<std::uintptr_t>(code)};
  (void)semihost(0x20, block);
  for (;;) {
  }
}

char command_line[4096];
char* arguments[128];

// SYS_GET_CMDLINE gives the arguments joined by spaces.
int split_command_line() {
  std::uintptr_t block[2] = {reinterpret_cast<std::uintptr_t>(command_line), sizeof command_line - 1};
  int argc = 0;
  if (semihost(0x15, block) == 0) {
    char* p = command_line;
    while (*p != '\0' && argc < 127) {
      while (*p == ' ') *p++ = '\0';
      if (*p == '\0') break;
      arguments[argc++] = p;
      while (*p != '\0' && *p != ' ') ++p;
    }
  }
  if (argc == 0) arguments[argc++] = const_cast<char*>("beeline_tests");
  arguments[argc] = nullptr;
  return argc;
}

}  // namespace

extern "C" void Reset_Handler() {
  // CP10 and CP11 full access: the FPU, before the first FP instruction.
  volatile std::uint32_t* const cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  *cpacr = *cpacr | (0xFu << 20);
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  for (std::uint32_t* p = __bss_start; p < __bss_end;) *p++ = 0;
  initialise_monitor_handles();
  for (auto** f = __preinit_array_start; f < __preinit_array_end; ++f) (**f)();
  for (auto** f = __init_array_start; f < __init_array_end; ++f) (**f)();
  const int argc = split_command_line();
  const int status = beeline_tests_main(argc, arguments);
  std::fflush(stdout);
  std::fflush(stderr);
  semihost_exit(status);
}

extern "C" void Fault_Handler() {
  std::fputs("beeline_tests: fault (HardFault, MemManage, BusFault or UsageFault)\n", stderr);
  semihost_exit(3);
}

using Vector = void (*)();
extern "C" __attribute__((section(".isr_vector"), used)) const Vector beeline_test_vectors[16] = {
    reinterpret_cast<Vector>(__StackTop), Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, nullptr, nullptr, nullptr, nullptr, Fault_Handler, Fault_Handler, nullptr, Fault_Handler,
    Fault_Handler};

// What newlib and libstdc++ reference but a bare board has not: no file
// system beyond semihosting's files, no entropy source, no shared objects.
extern "C" {
void* __dso_handle = nullptr;
void _init() {}
void _fini() {}
int mkdir(const char*, mode_t) {
  errno = ENOSYS;
  return -1;
}
char* getcwd(char*, std::size_t) {
  errno = ENOSYS;
  return nullptr;
}
int getentropy(void*, std::size_t) {
  errno = ENOSYS;
  return -1;
}
}
