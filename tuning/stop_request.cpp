#include "tuning/stop_request.h"

#include <atomic>

namespace ankletune::tuning {
namespace {
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "RequestStop must be signal-safe");
}  // namespace

void RequestStop() { g_stop.store(true); }
bool StopRequested() { return g_stop.load(); }

void ThrowIfStopRequested() {
  if (StopRequested()) {
    throw StopRequestedError("stop requested (SIGTERM): every finished evaluation is checkpointed");
  }
}

}  // namespace ankletune::tuning
