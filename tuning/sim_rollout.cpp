#include "tuning/sim_rollout.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "datasets/units.h"
#include "gait/analysis.h"
#include "gait/lyapunov.h"
#include "ident/quasi_stiffness.h"
#include "sim/simulate.h"

namespace ankletune::tuning {

int MinRolloutStrides(const StabilityWeights& weights) {
  const gait::AnalysisOptions analysis;
  size_t needed = 0;
  for (const std::string& name : WeightedMetricNames(weights)) {
    const bool lyapunov = name.rfind("lambda_", 0) == 0;
    needed = std::max(needed, lyapunov ? gait::WindowOptions{}.min_window_strides
                                       : analysis.min_kept_strides);
  }
  // The shared stride rule decides how many of n strides it drops.
  for (size_t n = 1;; ++n) {
    if (n - gait::DropFirstFor(n, analysis.strides) >= needed + 1) return static_cast<int>(n);
  }
}

RolloutFunction MakeSimulatedRollout(const TuneJob& job) {
  const double mass_kg = job.mass_kg;
  const double leg_length_m = job.leg_length_m;
  const double speed = job.speed_m_per_s;
  const int strides = job.strides;
  const std::string subject = job.subject_id;
  const gait::TimeNormalisation normalisation = job.lyapunov_normalisation;
  return [=](const ControllerSetting& s, const std::string& terrain, uint64_t seed) {
    using namespace datasets::units;
    sim::SimulationConfig config;
    config.subject.id = subject;
    config.subject.mass_kg = mass_kg;
    config.subject.leg_length_m = leg_length_m;
    const double k = terrain == "rigid" ? std::numeric_limits<double>::infinity()
                                        : KnPerMToNPerM(std::strtod(terrain.c_str(), nullptr));
    config.k_left_n_per_m = k;
    config.k_right_n_per_m = k;
    config.speed_m_per_s = speed;
    config.strides = strides;
    config.seed = seed;
    config.controller = s.admittance ? datasets::ControllerKind::kAdmittance
                                     : datasets::ControllerKind::kTibia;
    config.k_d_nm_per_rad = NmPerDegToNmPerRad(s.k_d_nm_per_deg);
    config.feedback_gain_k = s.feedback_gain_k;
    config.b_d_nms_per_rad = NmsPerDegToNmsPerRad(s.b_d_nms_per_deg);
    config.equilibrium_offset_rad = datasets::units::DegToRad(s.equilibrium_offset_deg);
    const sim::SimulationResult r = sim::Simulate(config);

    GaitMetrics m;
    m["fell"] = r.summary.fell ? 1.0 : 0.0;
    m["peak_motor_power_w"] = r.summary.peak_motor_power_w;
    const auto& q = r.session.prosthesis.ankle_angle_rad;
    if (!q.empty()) {
      m["ankle_angle_min_deg"] = RadToDeg(*std::min_element(q.begin(), q.end()));
      m["ankle_angle_max_deg"] = RadToDeg(*std::max_element(q.begin(), q.end()));
    }
    if (r.summary.fell) return m;  // the fall penalty carries the cost
    gait::AnalysisOptions ao;
    ao.quasi_stiffness = ident::MakeQuasiStiffnessEstimator();
    ao.lyapunov_time_normalisation = normalisation;
    // Simulated sessions are short by design: keep every stride the
    // simulation recorded, the analysis reduces the windows explicitly.
    const nlohmann::json analysis = gait::AnalyzeSession(r.session, ao);
    for (const auto& [name, v] : MetricsFromAnalysis(analysis)) m[name] = v;
    return m;
  };
}

}  // namespace ankletune::tuning
