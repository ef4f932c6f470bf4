// heap_probe.elf must NOT link: it calls malloc and operator new, which the
// firmware link wraps without a definition (firmware/CMakeLists.txt). The
// test firmware_no_heap_link builds it and expects the link to fail with
// "undefined reference to `__wrap_malloc'" and `__wrap__Znwj'.
#include <cstdlib>

struct Probe {
  int value;
};

// The pointers escape, so the compiler may not elide the allocations.
void* volatile g_escape;

extern "C" int FirmwareMain() {
  void* p = std::malloc(16);
  g_escape = p;
  Probe* q = new Probe{3};
  g_escape = q;
  return q->value;
}
