// A counting global operator new proves ProsthesisController::Step()
// allocates nothing over 10^6 steps (TC and AC, linear and cubic tables,
// with faults and a parameter swap in between).
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "controllers/prosthesis_controller.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replacements pair malloc with free; GCC's heuristic cannot see that
// every operator new here is ours.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 11
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace ankletune::controllers {
namespace {

constexpr int kSteps = 1000000;
constexpr double kPi = 3.14159265358979323846;

TEST(Allocation, CountingAllocatorSeesAllocations) {
  // The counter works: a heap allocation is seen.
  const long before = g_allocations.load();
  int* p = new int(3);
  EXPECT_EQ(g_allocations.load() - before, 1);
  delete p;
}

TEST(Allocation, NoHeapAllocationInOneMillionSteps) {
  static ProsthesisController ctl;  // ~25 KiB: kept off the test's stack
  ParameterBlock p = MakeDefaultParameterBlock();
  p.interpolation = static_cast<uint8_t>(Interpolation::kCubic);
  SealParameterBlock(&p);
  ctl.Init(p, ControllerMode::kAdmittance);
  static ParameterBlock swap = MakeDefaultParameterBlock();
  const long before = g_allocations.load();
  double checksum = 0.0;
  for (int i = 0; i < kSteps; ++i) {
    const double t = i * 1e-3, w = 2.0 * kPi / 1.47;
    SensorSample s{static_cast<float>(0.1 * std::sin(w * t)),
                   static_cast<float>(0.002 * std::sin(w * t + 0.4)),
                   static_cast<float>(0.3 * w * std::sin(w * t))};
    if (i >= 900000) s = SensorSample{0.0f, 0.0f, 0.0f};  // standing still: a safe instant
    if (i % 100000 == 50000) s.tibia_gyro_rad_per_s = std::nanf("");
    if (i % 100000 == 60000) ctl.ClearFaults();
    if (i == 400000) ctl.SetMode(ControllerMode::kTibia);
    if (i == 500000) ctl.RequestParameterSwap(swap);
    const ControlOutput o = ctl.Step(s, 1e-3f);
    checksum += static_cast<double>(o.motor_position_command_m);
  }
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0);
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_EQ(ctl.state().swaps_applied, 1u);
}

}  // namespace
}  // namespace ankletune::controllers
