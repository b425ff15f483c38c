// A firmware image that breaks the memory rules on purpose (heap, operator
// new, double arithmetic, 20 KB of initialised data): the test fw.<cpu>.memory_check_catches runs
// check_memory.cmake on it and expects it to fail, so that a check which
// cannot see a violation cannot pass.
#include <cstddef>
#include <cstdlib>
#include <new>

extern "C" char end[];
extern "C" void* _sbrk(std::ptrdiff_t n) {
  static char* brk = end;
  char* p = brk;
  brk += n;
  return p;
}

volatile double sink = 1.5;
volatile unsigned char initialised[20000] = {1};  // .data, as a nonzero member would make a matcher

int beeline_fw_main() {
  void* p = std::malloc(16);
  int* q = new (std::nothrow) int(3);
  sink = sink * static_cast<double>(*q);
  std::free(p);
  initialised[*q] = 2;
  return sink > 0.0 ? 0 : 1;
}
