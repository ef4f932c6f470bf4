// MPI execution of a tuning job: rank 0 runs the search and is the only
// writer of the checkpoint store; ranks 1..N-1 run rollouts.
//
// Protocol (MPI_COMM_WORLD, point to point): rank 0 sends each worker a
// task and a second one queued behind it (tag kTask: "<id> <EncodeTask>");
// the worker answers each (tag kResult: "<id> <EncodeOutcome>") and rank 0
// refills it from the queue, so no worker idles while work is queued (nor
// waits for rank 0 between two tasks) and one evaluation's seeds run on
// different workers at once. Tag kStop ends a worker. Waiting is an
// MPI_Iprobe poll with a sleep that backs off from 20 µs to 0.5 ms (rank 0)
// or 1 ms (workers): OpenMPI's blocking receive spins a core, which on an
// oversubscribed node steals it from the rollouts.
//
// Without MPI in the build (cmake: ANKLETUNE_HAVE_MPI off) every function
// here exists; MpiSession never activates and MakeMpiPool throws.
#pragma once

#include <memory>
#include <string>

#include "tuning/rollout_pool.h"

namespace ankletune::tuning {

// "Open MPI v4.1.4, ..." (the library's own version line) or "without MPI".
std::string MpiDescription();

// True when this process was started by mpirun/mpiexec or srun with an MPI
// plugin (OpenMPI's or PMIx's rank variables are set).
bool LaunchedByMpiLauncher();

class MpiSession {
 public:
  // Calls MPI_Init when `activate` and the build has MPI.
  explicit MpiSession(bool activate);
  // StopWorkers(), then MPI_Finalize (if active): an error on rank 0
  // still lets every rank leave.
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Rank 0: tells every worker to return from ServeRollouts (once).
  void StopWorkers();
 private:
  bool active_ = false;
  bool workers_stopped_ = false;
  int rank_ = 0;
  int size_ = 1;
};

// Rank 0 of an active session with size >= 2: the pool of ranks 1..N-1.
std::unique_ptr<RolloutPool> MakeMpiPool();

// Ranks > 0: runs tasks from rank 0 until it sends kStop.
void ServeRollouts(const RolloutFunction& rollout);

}  // namespace ankletune::tuning
