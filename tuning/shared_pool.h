// Several runs on one pool at once: each client (one terrain's search, on
// its own thread) submits its batches through its own RolloutPool, and the
// calling thread drives the shared pool, merging into one Run the batches of
// every client that is waiting, so the runs' rollouts interleave on the
// workers instead of one terrain's search leaving them idle between its
// batches. A client's outcomes are handed to it on its own thread, with its
// own task indices: what a client computes does not depend on the others.
//
// The shared pool is used from the calling thread only (MPI calls stay on
// one thread). The merge waits until every client still running has
// submitted (a client's serial search time is milliseconds against seconds
// of rollouts). The first client exception (in client order), or the
// pool's, ends every client and is rethrown after all have returned.
#pragma once

#include <functional>
#include <vector>

#include "tuning/rollout_pool.h"

namespace ankletune::tuning {

// `background` clients (work off the critical path, e.g. the references'
// fresh-seed rollouts, which no search waits for) do not hold a merge back:
// their tasks fill each merged run up to a multiple of the pool's width, so
// workers a search leaves idle run them, and run whole once only background
// clients are left.
void RunOnSharedPool(RolloutPool& pool, const std::vector<std::function<void(RolloutPool&)>>& clients,
                     const std::vector<std::function<void(RolloutPool&)>>& background = {});

}  // namespace ankletune::tuning
