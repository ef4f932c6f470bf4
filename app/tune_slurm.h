// `ankletune tune JOB --out DIR --emit-slurm`: the sbatch script that runs
// the job on a Slurm cluster and survives requeues.
//
// The script starts `ankletune tune JOB --out DIR --resume` under
// `srun --mpi=pmix --kill-on-bad-exit=1` (or `mpirun`), so every (re)start
// continues from DIR's checkpoints. `#SBATCH --requeue` lets Slurm (and
// `scontrol requeue`) restart it; `#SBATCH --signal=B:USR1@<s>` warns the
// batch shell before the time limit, which then stops the run (SIGTERM:
// checkpoints complete, exit 75) and requeues the job itself.
#pragma once

#include <filesystem>
#include <string>

namespace ankletune::app {

struct SlurmScriptOptions {
  std::filesystem::path ankletune;   // absolute path of this program
  std::filesystem::path job;         // absolute
  std::filesystem::path out_dir;     // absolute
  int ntasks = 9;                    // MPI ranks: 1 search + ntasks-1 workers
  std::string time_limit = "08:00:00";
  int signal_before_end_s = 300;
  std::string launcher = "srun";     // srun | mpirun
  std::string partition;             // empty: the cluster's default
};

std::string SlurmScript(const SlurmScriptOptions& o);

}  // namespace ankletune::app
