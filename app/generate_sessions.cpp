// The generate stage's sessions (see generate_sessions.h).
#include "app/generate_sessions.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "datasets/input_error.h"
#include "datasets/session_io.h"
#include "datasets/synth/session_generator.h"
#include "datasets/units.h"
#include "sim/simulate.h"
#include "sim/simulation_config.h"

namespace ankletune::app {
namespace {

namespace fs = std::filesystem;

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

struct Setting {
  bool admittance = false;
  double k_d_nm_per_deg = 0.0;
  double terrain_kn_per_m = 0.0;
  unsigned seed = 0;
};

std::vector<Setting> Settings(const GenerateSpec& g) {
  std::vector<Setting> out;
  unsigned index = 0;
  for (double terrain : g.terrains_kn_per_m) {
    out.push_back({false, 0.0, terrain, g.seed * 1000u + index++});
    for (double k : g.k_d_nm_per_deg) out.push_back({true, k, terrain, g.seed * 1000u + index++});
  }
  return out;
}

// Kinematic sessions whose stride-time and ankle-angle variability grow with
// the distance of K_d from k_best (stiffer ground favours a softer setting,
// as the paper observes AC helps most on soft ground); TC sits above every
// AC setting on soft ground. Synthetic data for the job layer, not physics.
void WriteSynthetic(const GenerateSpec& g, const Setting& s, const fs::path& dir) {
  const double k_best = s.terrain_kn_per_m >= 50.0 ? 14.0 : 17.0;
  datasets::synth::SessionGeneratorOptions o;
  o.seed = s.seed;
  o.strides = static_cast<size_t>(g.strides);
  o.body_mass_kg = g.mass_kg;
  const double d = s.admittance ? (s.k_d_nm_per_deg - k_best) / 5.0
                                : (s.terrain_kn_per_m >= 50.0 ? 1.2 : 1.6);
  o.stride_time_cv = 0.015 * (1.0 + 0.6 * d * d);
  o.angle_amplitude_cv = 0.03 * (1.0 + 0.5 * d * d);
  o.controller = s.admittance ? datasets::ControllerKind::kAdmittance : datasets::ControllerKind::kTibia;
  if (s.admittance) {
    o.k_d_nm_per_rad = datasets::units::NmPerDegToNmPerRad(s.k_d_nm_per_deg);
    o.quasi_stiffness_nm_per_rad = datasets::units::NmPerDegToNmPerRad(s.k_d_nm_per_deg * 0.8);
  }
  datasets::synth::GeneratedSession gs = datasets::synth::GenerateSession(o);
  gs.session.meta.subject.id = g.subject_id;
  gs.session.meta.subject.mass_kg = g.mass_kg;
  gs.session.meta.controller.feedback_gain_k = g.feedback_gain_k;
  gs.session.meta.terrain.k_left_n_per_m = datasets::units::KnPerMToNPerM(s.terrain_kn_per_m);
  gs.session.meta.terrain.k_right_n_per_m = datasets::units::KnPerMToNPerM(s.terrain_kn_per_m);
  gs.session.meta.source = "synthetic";
  gs.session.meta.notes = "ankletune run generate stage (synthetic), seed " + std::to_string(o.seed);
  datasets::WriteSession(dir / GeneratedSessionName(s.admittance, s.k_d_nm_per_deg, s.terrain_kn_per_m),
                         gs.session);
}

void WriteSimulated(const sim::SimulationConfig& base, const GenerateSpec& g, const Setting& s,
                    const fs::path& dir) {
  sim::SimulationConfig c = base;
  c.subject.id = g.subject_id;
  c.subject.mass_kg = g.mass_kg;
  c.strides = g.strides;
  c.seed = s.seed;
  c.k_left_n_per_m = c.k_right_n_per_m = datasets::units::KnPerMToNPerM(s.terrain_kn_per_m);
  c.controller = s.admittance ? datasets::ControllerKind::kAdmittance : datasets::ControllerKind::kTibia;
  if (s.admittance) {
    c.k_d_nm_per_rad = datasets::units::NmPerDegToNmPerRad(s.k_d_nm_per_deg);
    c.feedback_gain_k = g.feedback_gain_k;
  }
  const std::string name = GeneratedSessionName(s.admittance, s.k_d_nm_per_deg, s.terrain_kn_per_m);
  std::string error;
  if (!c.Validate(&error)) throw datasets::InputError("generate " + name + ": " + error);
  const sim::SimulationResult r = sim::Simulate(c);
  if (r.summary.fell) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " after %d strides (%.1f s%s): ", r.summary.strides,
                  r.summary.fall_time_s, r.summary.fell_in_warmup ? ", in the warm-up" : "");
    throw std::runtime_error("generate " + name + ": the simulated walker fell" + buf +
                             r.summary.fall_reason);
  }
  datasets::WriteSession(dir / name, r.session);
}

}  // namespace

std::string GeneratedSessionName(bool admittance, double k_d_nm_per_deg, double terrain_kn_per_m) {
  return (admittance ? "ac" + FormatNumber(k_d_nm_per_deg) : std::string("tc")) + "_" +
         FormatNumber(terrain_kn_per_m);
}

void GenerateSessions(const GenerateSpec& g, const fs::path& dir) {
  const std::vector<Setting> settings = Settings(g);
  if (g.source == "synthetic") {
    for (const Setting& s : settings) WriteSynthetic(g, s, dir);
    return;
  }
  if (g.source != "simulated") {
    throw datasets::InputError("generate.source: '" + g.source + "' is not simulated or synthetic");
  }
  const sim::SimulationConfig base =
      g.sim_config.empty() ? sim::SimulationConfig{} : sim::LoadSimulationConfig(g.sim_config);
  // Each trial is independent: a shared index hands them out to the threads;
  // the first failure is kept and rethrown after every thread has joined.
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&]() {
    for (size_t i = next++; i < settings.size(); i = next++) {
      try {
        WriteSimulated(base, g, settings[i], dir);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = settings.size();
      }
    }
  };
  const int n = std::max(1, std::min<int>(g.jobs, static_cast<int>(settings.size())));
  std::vector<std::thread> threads;
  for (int t = 0; t < n; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace ankletune::app
