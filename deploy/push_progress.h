// A one-line progress bar on stderr for push/rollback ("[#####-----] 52 %
// 6600/12684 bytes, transfer 1"), redrawn only when the figure changes.
#pragma once

#include <functional>

#include "deploy/can_host.h"

namespace ankletune::deploy {

// A progress callback for CanHostOptions::progress; finish with a newline
// via EndProgressLine().
std::function<void(const PushProgress&)> StderrProgressBar();
void EndProgressLine();

}  // namespace ankletune::deploy
