// The unit of work of a tuning job — one rollout: a controller setting on a
// terrain with one seed — and the pools that run many of them: threads on
// this machine (`-j N`) or MPI worker ranks (mpi_pool.h).
//
// A pool only decides where and when a task runs, never what it computes:
// a task's outcome is a deterministic function of the task, so a job's
// result does not depend on the pool, its width, or the order in which
// tasks finish. Outcomes are handed back on the calling thread, one at a
// time, as they finish (the caller records checkpoints and progress there,
// so the store has a single writer).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tuning/tune_job.h"

namespace ankletune::tuning {

struct RolloutTask {
  ControllerSetting setting;
  std::string terrain;
  uint64_t seed = 0;
};

struct RolloutOutcome {
  GaitMetrics metrics;
  std::string error;   // non-empty: the rollout threw this message
};

using OutcomeCallback = std::function<void(size_t task_index, const RolloutOutcome&)>;

class RolloutPool {
 public:
  virtual ~RolloutPool() = default;
  // Runs every task, calling `done` on the calling thread once per task as
  // it finishes. Between outcomes it checks StopRequested() and then throws
  // StopRequestedError (tasks in flight are abandoned, nothing is recorded
  // for them).
  virtual void Run(const std::vector<RolloutTask>& tasks, const OutcomeCallback& done) = 0;
  // Rollouts that can run at once.
  virtual int width() const = 0;
  // e.g. "2 threads", "4 MPI worker ranks".
  virtual std::string Describe() const = 0;
};

// Runs a rollout, turning an exception into the outcome's error.
RolloutOutcome RunOneRollout(const RolloutFunction& rollout, const RolloutTask& task);

// `threads` worker threads (1: the calling thread only).
std::unique_ptr<RolloutPool> MakeThreadPool(RolloutFunction rollout, int threads);

// Exact text forms for sending tasks and outcomes between processes: every
// double travels as its bit pattern (NaN and ±inf included).
std::string EncodeTask(const RolloutTask& task);
RolloutTask DecodeTask(const std::string& text);
std::string EncodeOutcome(const RolloutOutcome& outcome);
RolloutOutcome DecodeOutcome(const std::string& text);

}  // namespace ankletune::tuning
