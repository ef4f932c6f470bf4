#include "app/tune_slurm.h"

#include <sstream>

namespace ankletune::app {
namespace {

// Single-quoted for bash.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string SlurmScript(const SlurmScriptOptions& o) {
  const std::string launch = o.launcher == "mpirun"
                                 ? "mpirun --allow-run-as-root -n \"$SLURM_NTASKS\""
                                 : "srun --mpi=pmix --kill-on-bad-exit=1";
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `ankletune tune --emit-slurm`. Submit with: sbatch " << Quote((o.out_dir / "tune.sbatch").string()) << "\n"
    << "# Every start resumes from the checkpoints in the output directory, so a\n"
    << "# requeue (Slurm's, `scontrol requeue`, or ours before the time limit)\n"
    << "# loses at most the evaluations in flight. Exit 75: stopped, resumable.\n"
    << "#SBATCH --job-name=ankletune-tune\n"
    << "#SBATCH --ntasks=" << o.ntasks << "\n"
    << "#SBATCH --time=" << o.time_limit << "\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --signal=B:USR1@" << o.signal_before_end_s << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --output=" << (o.out_dir / "slurm-%j.out").string() << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  s << "set -u\n"
    << "child=\n"
    << "stop_child() { [ -n \"$child\" ] && kill -TERM \"$child\" 2>/dev/null; [ -n \"$child\" ] && wait \"$child\"; }\n"
    << "# Time limit near: stop cleanly, then queue the job again.\n"
    << "trap 'echo \"ankletune: time limit near, requeueing $SLURM_JOB_ID\"; stop_child; "
       "scontrol requeue \"$SLURM_JOB_ID\"; exit 0' USR1\n"
    << "trap 'stop_child; exit 75' TERM\n"
    << launch << " " << Quote(o.ankletune.string()) << " tune " << Quote(o.job.string())
    << " --out " << Quote(o.out_dir.string()) << " --resume &\n"
    << "child=$!\n"
    << "wait \"$child\"\n"
    << "rc=$?\n"
    << "child=\n"
    << "exit $rc\n";
  return s.str();
}

}  // namespace ankletune::app
