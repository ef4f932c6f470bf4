// The main job: `ankletune run JOB.toml --out DIR` chains the stages a job
// file names (issue 12):
//
//   generate → fit_lut → analyze → compare → tune → export → push → summary
//
// generate  makes the example's sessions (app/generate_sessions.h): one
//           subject, TC and AC at each K_d on each terrain, simulated by
//           sim/ (default) or kinematic synthetic, fixed seeds;
// fit_lut   ident/ LUT fit of the calibration sweeps (`fit-lut`);
// analyze   gait/ analysis of every session (`analyze`);
// compare   AC sessions against the TC baseline (`compare`);
// tune      tuning/ job over the sessions (`tune`; source logged by default);
// export    the tuned parameter set(s), with the fitted LUT when fit_lut ran;
// push      each exported set through a CAN interface (or the simulated
//           device) recorded as a candump log (`push --log`);
// summary   DIR/summary.md: tuned vs TC vs the paper's AC settings.
//
// Every stage writes under DIR/<stage>/ and, last, DIR/<stage>/stamp.txt
// holding the hash of its inputs (its job table, the bytes of its input
// files, the stamps of the stages it reads). A stage whose stamp matches is
// reported "cached" and not run; otherwise its directory is cleared and it
// runs ("ran"). A failed stage throws, naming the stage and the tail of its
// log (DIR/<stage>/log.txt); stages that completed keep their outputs and
// stamps. Stages other than generate run the built `ankletune` binary itself
// so each stays exactly the command a user would type.
//
// Job file keys (TOML; unknown keys are errors; paths relative to the job):
//   [generate] source = "simulated" | "synthetic", sim_config (a base
//              `simulate` TOML), jobs (threads), seed, strides, subject_id,
//              mass_kg, terrains_kn_per_m = [..], k_d_nm_per_deg = [..],
//              feedback_gain_k
//   [fit_lut]  sweeps = [..], grid = "NxM", robust = "huber"
//   [analyze]  sessions = [..] (default: the generated ones), no_stability
//   [compare]  alpha
//   [tune]     any key of a tuning job (tuning/tune_job.h); [tune.logged]
//              sessions default to the job's sessions
//   [export]   format = "bin" | "json" | "header", subject, set_id, generation
//   [push]     iface = "sim" | "can0" | "vcan0", node, log = true
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ankletune::app {

struct RunJobOptions {
  std::filesystem::path job_file;
  std::filesystem::path out_dir;
  std::filesystem::path binary;   // the ankletune executable the stages run
  bool force = false;             // ignore stamps: run every stage
  bool report_available = true;   // the binary has the `report` command
  std::function<void(const std::string&)> print;  // one line per stage
};

struct StageOutcome {
  std::string name;
  bool cached = false;
  std::string input_hash;
  double seconds = 0.0;
};

// Runs the job; throws datasets::InputError for a bad job file and
// std::runtime_error naming the stage that failed.
std::vector<StageOutcome> RunJob(const RunJobOptions& options);

}  // namespace ankletune::app
