// Tuning from logged trials: a smooth surrogate of each stability metric
// over the parameters the trials were recorded at, its uncertainty, the
// optimum inside the tested range, and the next setting worth recording.
//
// Each metric y (λ_S, λ_L per direction, MOS per side, quasi-stiffness) is
// modelled as a quadratic in the scaled parameters z (degree reduced to what
// the number of distinct settings supports):
//
//   y(z) = φ(z)ᵀ β,   β = argmin Σ_trials Σ_samples ((y_ij − φ(z_i)ᵀ β) / σ_i)²
//
// fitted with Ceres (samples = the per-window λ or per-stride MOS values of
// trial i; σ_i their SD), with the covariance C of β from ceres::Covariance,
// so Var y(z) = φ(z)ᵀ C φ(z). The stability cost (stability_cost.h) of the
// predicted metrics is minimised with Ipopt inside the tested range. The
// suggested next trial is, among settings whose predicted cost is within one
// SD of the optimum, the one where the surrogate is most uncertain.
//
// Replay check: the logged moment profile of a trial is run through the
// controllers/ ProsthesisController with the candidate parameters on a
// quasi-static series-elastic ankle (SeaAnkleMoment(x, q) = M_logged(t),
// the motor following its command with a first-order lag), predicting the
// ankle trajectory and the quasi-stiffness before anyone walks on it.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "controllers/parameter_block.h"
#include "datasets/session.h"
#include "tuning/stability_cost.h"

namespace ankletune::tuning {

struct TuneJob;

// One logged trial reduced to what the surrogate needs.
struct LoggedTrial {
  std::string name;
  std::string terrain;                    // "rigid" or kN/m
  bool admittance = false;
  std::vector<double> x;                  // parameter vector (job order)
  std::map<std::string, std::vector<double>> samples;  // metric -> samples
};

// A fitted surrogate of one metric.
class MetricSurrogate {
 public:
  // z: scaled settings of the trials, samples per trial. Throws
  // std::invalid_argument when no trial has samples.
  void Fit(const std::vector<std::vector<double>>& z,
           const std::vector<std::vector<double>>& samples);
  double Mean(const std::vector<double>& z) const;
  double Sd(const std::vector<double>& z) const;
  std::vector<double> Gradient(const std::vector<double>& z) const;
  int degree() const { return degree_; }

 private:
  std::vector<double> Basis(const std::vector<double>& z) const;
  int n_ = 0;
  int degree_ = 0;
  std::vector<double> beta_;
  std::vector<double> covariance_;  // p×p row-major
};

struct ReplayPrediction {
  double quasi_stiffness_nm_per_deg = 0.0;   // slope over 20-85 % of stance
  double ankle_angle_min_deg = 0.0, ankle_angle_max_deg = 0.0;
  double peak_motor_speed_mm_per_s = 0.0;
  int faults = 0;                            // controllers/ fault mask seen
  int strides_used = 0;
};

// Runs the logged prosthesis data of `session` through the controllers/
// code: `base` is the device's parameter set (tables, TC settings), with the
// admittance parameters replaced by those given (N·m/deg, -, N·m·s/deg).
ReplayPrediction ReplayLoggedTrial(const datasets::Session& session,
                                   const controllers::ParameterBlock& base,
                                   double k_d_nm_per_deg, double feedback_gain_k,
                                   double b_d_nms_per_deg);

// The whole logged-source job: analyse the sessions, fit, optimise, suggest,
// replay. Returns the result JSON ("runs": one per terrain).
nlohmann::json RunLoggedJob(const TuneJob& job, const std::filesystem::path& out_dir);

}  // namespace ankletune::tuning
