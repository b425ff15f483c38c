// Cortex-M start-up for the MPS2 boards under QEMU (AN500: Cortex-M7, AN386:
// Cortex-M4F), with mps2.ld: the vector table, then at reset the FPU enabled
// (CPACR) before any floating-point instruction, .data copied from flash,
// .bss zeroed, the stack painted (to measure its use), the static
// constructors run (.preinit_array, .init_array), beeline_fw_main(), and its status
// handed to the host by semihosting.
#include <cstddef>
#include <cstdint>

#include "semihosting.hpp"

extern "C" {
extern std::uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern std::uint32_t __stack_start[], __StackTop[];
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
[[noreturn]] void Reset_Handler();
[[noreturn]] void Fault_Handler();
}

namespace {
constexpr std::uint32_t stack_paint = 0x5AA5C33Cu;
}

// Bytes of the stack ever used (the painted words overwritten), for the report.
std::size_t beeline_fw_stack_used() noexcept {
  const std::uint32_t* p = __stack_start;
  while (p < __StackTop && *p == stack_paint) ++p;
  return static_cast<std::size_t>(reinterpret_cast<const char*>(__StackTop) - reinterpret_cast<const char*>(p));
}

int beeline_fw_main();  // main_mcu.cpp (C++ code may not call main)

extern "C" void Reset_Handler() {
  // CP10 and CP11 full access: the FPU, before the first FP instruction.
  volatile std::uint32_t* const cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  *cpacr = *cpacr | (0xFu << 20);
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  for (std::uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end;) *dst++ = 0;
  // Paint the stack below the current frame.
  std::uint32_t* sp = nullptr;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = __stack_start; p < sp - 64;) *p++ = stack_paint;
  for (auto** f = __preinit_array_start; f < __preinit_array_end; ++f) (**f)();
  for (auto** f = __init_array_start; f < __init_array_end; ++f) (**f)();
  beeline_fw::semihosting::exit(beeline_fw_main());
}

extern "C" void Fault_Handler() {
  beeline_fw::semihosting::console("beeline firmware: fault\n");
  beeline_fw::semihosting::exit(3);
}

// The vector table: initial stack pointer, reset, then every exception to
// the fault handler (NMI, HardFault, MemManage, BusFault, UsageFault,
// reserved x4, SVC, DebugMon, reserved, PendSV, SysTick).
using Vector = void (*)();
extern "C" __attribute__((section(".isr_vector"), used)) const Vector beeline_fw_vectors[16] = {
    reinterpret_cast<Vector>(__StackTop), Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, nullptr, nullptr, nullptr, nullptr, Fault_Handler, Fault_Handler, nullptr, Fault_Handler,
    Fault_Handler};
