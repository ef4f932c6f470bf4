// The generate stage of `ankletune run`: the example's sessions, one subject,
// TC and AC at each K_d on each terrain, named tc_<kN/m> and ac<K_d>_<kN/m>.
//
// Two sources:
// - "simulated" (default): sim::Simulate, the MuJoCo walker with the real
//   controllers/ code on the prosthesis, one trial per setting with its own
//   seed (seed * 1000 + index), run on `jobs` threads. A trial that falls
//   fails the stage, naming the session, the fall's time and cause.
// - "synthetic": datasets/synth kinematic sessions with a planted stiffness
//   optimum per terrain (no physics; fast, for tests of the job layer).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ankletune::app {

struct GenerateSpec {
  std::string source = "simulated";  // "simulated" | "synthetic"
  unsigned seed = 7;
  int strides = 200;
  std::string subject_id = "S1";
  double mass_kg = 59.0;
  double feedback_gain_k = 0.45;
  std::vector<double> terrains_kn_per_m{63.0, 25.0};
  std::vector<double> k_d_nm_per_deg{10.0, 15.0, 20.0};
  std::filesystem::path sim_config;  // optional base `simulate` config (TOML)
  int jobs = 2;                      // simulation threads
};

// The session directory name of one setting.
std::string GeneratedSessionName(bool admittance, double k_d_nm_per_deg, double terrain_kn_per_m);

// Writes every session under `dir`; throws datasets::InputError for a bad
// base config and std::runtime_error for a trial that fell.
void GenerateSessions(const GenerateSpec& spec, const std::filesystem::path& dir);

}  // namespace ankletune::app
