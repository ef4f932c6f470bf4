// A request to stop a tuning job cleanly (SIGTERM from Slurm, mpirun or the
// user): the job finishes the record it is writing, leaves every finished
// evaluation in its checkpoint store and throws StopRequestedError, which
// `ankletune tune` turns into exit code kExitResumable.
//
// RequestStop() only stores to a lock-free atomic, so a signal handler may
// call it.
#pragma once

#include <stdexcept>
#include <string>

namespace ankletune::tuning {

// EX_TEMPFAIL of sysexits.h: "try again later" — run the same command with
// --resume to continue.
constexpr int kExitResumable = 75;

void RequestStop();
bool StopRequested();

struct StopRequestedError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws StopRequestedError if a stop was requested.
void ThrowIfStopRequested();

}  // namespace ankletune::tuning
