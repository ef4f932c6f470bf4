#include "tuning/logged_surrogate.h"

#include <ceres/ceres.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ankletune_version.h"
#include "controllers/parameter_block.h"
#include "controllers/prosthesis_controller.h"
#include "controllers/sea_geometry.h"
#include "datasets/input_error.h"
#include "datasets/session_io.h"
#include "datasets/units.h"
#include "gait/analysis.h"
#include "tuning/smooth_nlp.h"
#include "tuning/tune_job.h"

namespace ankletune::tuning {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int BasisSize(int n, int degree) {
  if (degree == 0) return 1;
  if (degree == 1) return 1 + n;
  return 1 + n + n * (n + 1) / 2;
}

// Residual (y − φᵀβ)/σ for one sample: linear in β, analytic Jacobian.
class SampleResidual : public ceres::CostFunction {
 public:
  SampleResidual(std::vector<double> phi, double y, double sigma)
      : phi_(std::move(phi)), y_(y), inv_sigma_(1.0 / sigma) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(phi_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double pred = 0.0;
    for (size_t k = 0; k < phi_.size(); ++k) pred += phi_[k] * parameters[0][k];
    residuals[0] = (y_ - pred) * inv_sigma_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (size_t k = 0; k < phi_.size(); ++k) jacobians[0][k] = -phi_[k] * inv_sigma_;
    }
    return true;
  }

 private:
  std::vector<double> phi_;
  double y_;
  double inv_sigma_;
};

double SampleMean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double SampleSd(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = SampleMean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

std::vector<double> MetricSurrogate::Basis(const std::vector<double>& z) const {
  std::vector<double> phi{1.0};
  if (degree_ >= 1) {
    for (int i = 0; i < n_; ++i) phi.push_back(z[i]);
  }
  if (degree_ >= 2) {
    for (int i = 0; i < n_; ++i) {
      for (int j = i; j < n_; ++j) phi.push_back(z[i] * z[j]);
    }
  }
  return phi;
}

void MetricSurrogate::Fit(const std::vector<std::vector<double>>& z,
                          const std::vector<std::vector<double>>& samples) {
  if (z.empty() || z.size() != samples.size()) {
    throw std::invalid_argument("metric surrogate: no trials");
  }
  n_ = static_cast<int>(z[0].size());
  std::set<std::vector<double>> distinct;
  for (size_t i = 0; i < z.size(); ++i) {
    if (!samples[i].empty()) distinct.insert(z[i]);
  }
  if (distinct.empty()) throw std::invalid_argument("metric surrogate: no samples");
  const int m = static_cast<int>(distinct.size());
  degree_ = m >= BasisSize(n_, 2) ? 2 : (m >= BasisSize(n_, 1) ? 1 : 0);
  const int p = BasisSize(n_, degree_);
  beta_.assign(p, 0.0);

  // σ per trial: the spread of its samples, floored by a fraction of the
  // overall spread so a trial with one sample is not infinitely trusted.
  std::vector<double> all;
  for (const auto& s : samples) all.insert(all.end(), s.begin(), s.end());
  const double floor_sd = std::max(1e-9, 0.05 * SampleSd(all) + 1e-6 * std::abs(SampleMean(all)));

  ceres::Problem problem;
  for (size_t i = 0; i < z.size(); ++i) {
    if (samples[i].empty()) continue;
    const double sd = std::max(SampleSd(samples[i]), floor_sd);
    // Treat the trial's samples as one observation of its mean: windows of
    // one trial overlap and are not independent.
    problem.AddResidualBlock(new SampleResidual(Basis(z[i]), SampleMean(samples[i]), sd), nullptr,
                             beta_.data());
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 20;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  covariance_.assign(static_cast<size_t>(p) * p, 0.0);
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = -1;  // pseudo-inverse for exactly determined fits
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> blocks{{beta_.data(), beta_.data()}};
  if (covariance.Compute(blocks, &problem)) {
    covariance.GetCovarianceBlock(beta_.data(), beta_.data(), covariance_.data());
  }
}

double MetricSurrogate::Mean(const std::vector<double>& z) const {
  const std::vector<double> phi = Basis(z);
  double v = 0.0;
  for (size_t k = 0; k < phi.size(); ++k) v += phi[k] * beta_[k];
  return v;
}

double MetricSurrogate::Sd(const std::vector<double>& z) const {
  const std::vector<double> phi = Basis(z);
  const size_t p = phi.size();
  double v = 0.0;
  for (size_t a = 0; a < p; ++a) {
    for (size_t b = 0; b < p; ++b) v += phi[a] * covariance_[a * p + b] * phi[b];
  }
  return std::sqrt(std::max(0.0, v));
}

std::vector<double> MetricSurrogate::Gradient(const std::vector<double>& z) const {
  std::vector<double> g(n_, 0.0);
  if (degree_ >= 1) {
    for (int i = 0; i < n_; ++i) g[i] = beta_[1 + i];
  }
  if (degree_ >= 2) {
    int k = 1 + n_;
    for (int i = 0; i < n_; ++i) {
      for (int j = i; j < n_; ++j, ++k) {
        g[i] += beta_[k] * z[j];
        g[j] += beta_[k] * z[i];
      }
    }
  }
  return g;
}

ReplayPrediction ReplayLoggedTrial(const datasets::Session& session,
                                   const controllers::ParameterBlock& base,
                                   double k_d_nm_per_deg, double feedback_gain_k,
                                   double b_d_nms_per_deg) {
  namespace ctl = controllers;
  using datasets::units::NmPerDegToNmPerRad;
  using datasets::units::NmsPerDegToNmsPerRad;
  const auto& log = session.prosthesis;
  if (log.size() < 10) {
    throw datasets::InputError("replay: session has no prosthesis log to replay");
  }
  ctl::ParameterBlock params = base;
  params.admittance.k_d_nm_per_rad = static_cast<float>(NmPerDegToNmPerRad(k_d_nm_per_deg));
  params.admittance.feedback_gain_k = static_cast<float>(feedback_gain_k);
  params.admittance.b_d_nms_per_rad = static_cast<float>(NmsPerDegToNmsPerRad(b_d_nms_per_deg));
  ctl::SealParameterBlock(&params);
  if (ctl::ValidateParameterBlock(params) != ctl::ParameterFault::kNone) {
    throw datasets::InputError("replay: the candidate parameters fail the device validator");
  }
  ctl::ProsthesisController controller;
  controller.Init(params, ctl::ControllerMode::kAdmittance);
  const ctl::SeaGeometry geometry;

  // The device runs at 500 Hz; the log is at its own rate: sub-step it.
  constexpr int kSubsteps = 5;
  constexpr double kMotorBandwidthHz = 25.0;  // ROA-class ball-screw position loop  // ROA-class ball-screw position loop
  double x = log.motor_position_m[0];
  double q = log.ankle_angle_rad[0];
  ReplayPrediction p;
  p.ankle_angle_min_deg = 1e9;
  p.ankle_angle_max_deg = -1e9;
  std::vector<double> q_pred(log.size(), q), m_ext(log.size(), 0.0);
  for (size_t i = 1; i < log.size(); ++i) {
    const double dt = (log.time_s[i] - log.time_s[i - 1]) / kSubsteps;
    const double m_target = std::isfinite(log.ankle_moment_nm[i]) ? log.ankle_moment_nm[i] : 0.0;
    for (int s = 0; s < kSubsteps; ++s) {
      const ctl::SensorSample in{static_cast<float>(q), static_cast<float>(x),
                                 static_cast<float>(std::isfinite(log.tibia_gyro_rad_per_s[i])
                                                        ? log.tibia_gyro_rad_per_s[i]
                                                        : 0.0)};
      const ctl::ControlOutput out = controller.Step(in, static_cast<float>(dt));
      p.faults |= static_cast<int>(out.faults);
      const double alpha = 1.0 - std::exp(-2.0 * datasets::units::kPi * kMotorBandwidthHz * dt);
      const double x_new = x + alpha * (static_cast<double>(out.motor_position_command_m) - x);
      p.peak_motor_speed_mm_per_s =
          std::max(p.peak_motor_speed_mm_per_s, std::abs(x_new - x) / dt * 1e3);
      x = x_new;
      // Quasi-static ankle: the angle at which the spring carries the logged
      // moment (Newton on SeaAnkleMoment, monotone in q).
      for (int it = 0; it < 20; ++it) {
        const double f =
            static_cast<double>(ctl::SeaAnkleMoment(geometry, static_cast<float>(x), static_cast<float>(q))) - m_target;
        const double dfdq = static_cast<double>(
            ctl::SeaPassiveStiffness(geometry, static_cast<float>(x), static_cast<float>(q)));
        if (!(dfdq > 0)) break;
        const double step = f / dfdq;
        q -= step;
        if (std::abs(step) < 1e-7) break;
      }
    }
    q_pred[i] = q;
    m_ext[i] = m_target;
    p.ankle_angle_min_deg = std::min(p.ankle_angle_min_deg, datasets::units::RadToDeg(q));
    p.ankle_angle_max_deg = std::max(p.ankle_angle_max_deg, datasets::units::RadToDeg(q));
  }
  // Quasi-stiffness of the replayed loading: slope of M on q over the part
  // of each loading phase between 20 % and 85 % of its peak moment.
  double sxx = 0, sxy = 0, sx = 0, sy = 0;
  int n = 0;
  double peak = 0.0;
  for (double m : m_ext) peak = std::max(peak, m);
  bool loading = false;
  // The first strides are the tibia phase estimator's warm-up (no stride
  // length yet): like the analysis, leave them out.
  const size_t first = log.size() / 4;
  for (size_t i = std::max<size_t>(1, first); i < log.size(); ++i) {
    loading = m_ext[i] > m_ext[i - 1];
    if (!loading || m_ext[i] < 0.2 * peak || m_ext[i] > 0.85 * peak) continue;
    const double qd = datasets::units::RadToDeg(q_pred[i]);
    sx += qd;
    sy += m_ext[i];
    sxx += qd * qd;
    sxy += qd * m_ext[i];
    ++n;
  }
  if (n >= 10) {
    const double den = n * sxx - sx * sx;
    p.quasi_stiffness_nm_per_deg = den > 0 ? (n * sxy - sx * sy) / den : 0.0;
  }
  p.strides_used = n;
  return p;
}

namespace {

std::string TerrainName(const datasets::TerrainInfo& t) {
  if (!std::isfinite(t.k_left_n_per_m)) return "rigid";
  std::ostringstream os;
  os << std::round(t.k_left_n_per_m / 1e3);
  return os.str();
}

// Samples of each metric from one analysis: per-window λ, per-stride MOS,
// the quasi-stiffness summary.
std::map<std::string, std::vector<double>> SamplesFromAnalysis(const json& a) {
  std::map<std::string, std::vector<double>> s;
  auto values = [](const json& node) {
    std::vector<double> v;
    if (node.is_array()) {
      for (const auto& e : node) {
        if (e.is_number()) v.push_back(e.get<double>());
      }
    }
    return v;
  };
  for (const char* d : {"ml", "ap", "vt"}) {
    if (!a.contains("lyapunov") || !a["lyapunov"].contains(d)) continue;
    const json& l = a["lyapunov"][d];
    for (const char* which : {"lambda_s", "lambda_l"}) {
      std::vector<double> v;
      if (l.contains("windows") && l["windows"].is_array()) {
        for (const auto& w : l["windows"]) {
          if (w.is_object() && w.contains(which) && w[which].is_number()) v.push_back(w[which].get<double>());
        }
      }
      if (v.empty() && l.contains(which) && l[which].contains("mean")) {
        v.push_back(l[which]["mean"].get<double>());
      }
      if (!v.empty()) s[std::string(which) + "_" + d] = v;
    }
  }
  for (const char* side : {"left", "right"}) {
    if (!a.contains("mos") || !a["mos"].contains(side)) continue;
    for (const char* which : {"ml", "ap"}) {
      const std::string key = std::string(which) + "_mm";
      if (!a["mos"][side].contains(key)) continue;
      const json& node = a["mos"][side][key];
      std::vector<double> v = node.contains("values") ? values(node["values"]) : std::vector<double>{};
      if (v.empty() && node.contains("mean")) v.push_back(node["mean"].get<double>());
      if (!v.empty()) s[std::string("mos_") + which + "_" + side + "_mm"] = v;
    }
  }
  if (a.contains("quasi_stiffness") && a["quasi_stiffness"].contains("at_60pct_stance_nm_per_deg") &&
      a["quasi_stiffness"]["at_60pct_stance_nm_per_deg"].is_number()) {
    s["quasi_stiffness_nm_per_deg"] = {a["quasi_stiffness"]["at_60pct_stance_nm_per_deg"].get<double>()};
  }
  return s;
}

}  // namespace

json RunLoggedJob(const TuneJob& job, const fs::path& out_dir) {
  (void)out_dir;
  struct Loaded {
    LoggedTrial trial;
    datasets::Session session;
  };
  std::vector<Loaded> loaded;
  for (const auto& dir : job.logged_sessions) {
    Loaded l;
    l.session = datasets::ReadSession(dir);
    gait::AnalysisOptions ao;
    ao.lyapunov_time_normalisation = job.lyapunov_normalisation;
    const json analysis = gait::AnalyzeSession(l.session, ao);
    l.trial.name = dir.filename().string();
    l.trial.terrain = TerrainName(l.session.meta.terrain);
    l.trial.admittance = l.session.meta.controller.kind == datasets::ControllerKind::kAdmittance;
    ControllerSetting s;
    s.k_d_nm_per_deg = datasets::units::NmPerRadToNmPerDeg(l.session.meta.controller.k_d_nm_per_rad);
    s.feedback_gain_k = l.session.meta.controller.feedback_gain_k;
    s.b_d_nms_per_deg = datasets::units::NmsPerRadToNmsPerDeg(l.session.meta.controller.b_d_nms_per_rad);
    for (const auto& v : job.variables) {
      if (v.name == "K_d_nm_per_deg") l.trial.x.push_back(s.k_d_nm_per_deg);
      if (v.name == "K") l.trial.x.push_back(s.feedback_gain_k);
      if (v.name == "B_d_nms_per_deg") l.trial.x.push_back(s.b_d_nms_per_deg);
    }
    l.trial.samples = SamplesFromAnalysis(analysis);
    GaitMetrics present;
    for (const auto& [name, values] : l.trial.samples) {
      if (!values.empty()) present[name] = values.front();
    }
    const std::string missing = MissingWeightedMetrics(present, job.weights);
    if (!missing.empty()) {
      throw datasets::InputError(dir.string() + ": weighted metrics not computed from this "
                                 "session (" + missing + "); the cost would read them as 0: "
                                 "give them weight 0 in [weights] or record a longer trial");
    }
    loaded.push_back(std::move(l));
  }

  std::map<std::string, std::vector<const Loaded*>> by_terrain;
  for (const auto& l : loaded) by_terrain[l.trial.terrain].push_back(&l);

  json runs = json::array();
  for (const auto& [terrain, trials] : by_terrain) {
    GaitMetrics tc;
    std::vector<const Loaded*> ac;
    for (const Loaded* l : trials) {
      if (l->trial.admittance) {
        ac.push_back(l);
      } else {
        for (const auto& [k, v] : l->trial.samples) tc[k] = SampleMean(v);
      }
    }
    if (ac.empty()) {
      throw datasets::InputError("logged job: terrain " + terrain +
                                 " has no admittance-controller trial to learn from");
    }
    if (tc.empty()) {
      throw datasets::InputError("logged job: terrain " + terrain +
                                 " has no tibia-controller (baseline) trial");
    }
    // Tested range per variable, scaled to [0, 1].
    const size_t n = job.variables.size();
    std::vector<double> lo(n, 1e300), hi(n, -1e300);
    for (const Loaded* l : ac) {
      for (size_t i = 0; i < n; ++i) {
        lo[i] = std::min(lo[i], l->trial.x[i]);
        hi[i] = std::max(hi[i], l->trial.x[i]);
      }
    }
    std::vector<size_t> varied;
    for (size_t i = 0; i < n; ++i) {
      if (hi[i] > lo[i]) varied.push_back(i);
    }
    if (varied.empty()) {
      throw datasets::InputError("logged job: terrain " + terrain +
                                 ": every admittance trial used the same parameters; record at "
                                 "least two settings");
    }
    auto scale = [&](const std::vector<double>& x) {
      std::vector<double> z;
      for (size_t i : varied) z.push_back((x[i] - lo[i]) / (hi[i] - lo[i]));
      return z;
    };
    auto unscale = [&](const std::vector<double>& z) {
      std::vector<double> x(n);
      for (size_t i = 0; i < n; ++i) x[i] = lo[i];
      for (size_t k = 0; k < varied.size(); ++k) x[varied[k]] = lo[varied[k]] + z[k] * (hi[varied[k]] - lo[varied[k]]);
      return x;
    };
    std::set<std::string> metric_names;
    for (const Loaded* l : ac) {
      for (const auto& [k, v] : l->trial.samples) metric_names.insert(k);
    }
    std::map<std::string, MetricSurrogate> surrogates;
    for (const auto& name : metric_names) {
      std::vector<std::vector<double>> zs, samples;
      for (const Loaded* l : ac) {
        zs.push_back(scale(l->trial.x));
        const auto it = l->trial.samples.find(name);
        samples.push_back(it == l->trial.samples.end() ? std::vector<double>{} : it->second);
      }
      surrogates[name].Fit(zs, samples);
    }
    // Smooth cost of predicted metrics (regularisation toward the start).
    std::vector<double> u_start;
    for (size_t i = 0; i < n; ++i) {
      u_start.push_back((job.variables[i].start - job.variables[i].lower) /
                        (job.variables[i].upper - job.variables[i].lower));
    }
    auto predicted = [&](const std::vector<double>& z) {
      GaitMetrics m;
      for (const auto& [k, s] : surrogates) m[k] = s.Mean(z);
      return m;
    };
    auto cost_at = [&](const std::vector<double>& z) {
      const std::vector<double> x = unscale(z);
      std::vector<double> u(n);
      for (size_t i = 0; i < n; ++i) {
        u[i] = (x[i] - job.variables[i].lower) / (job.variables[i].upper - job.variables[i].lower);
      }
      return StabilityCost(predicted(z), tc, job.weights, SettingFromVector(job, x).k_d_nm_per_deg,
                           u, u_start);
    };
    const size_t nz = varied.size();
    SmoothFunction f{cost_at, [&](const std::vector<double>& z) {
                       // The cost is a smooth function of smooth surrogates:
                       // central differences of it are exact to rounding.
                       std::vector<double> g(nz);
                       constexpr double kH = 1e-6;
                       for (size_t i = 0; i < nz; ++i) {
                         std::vector<double> a = z, b = z;
                         a[i] += kH;
                         b[i] -= kH;
                         g[i] = (cost_at(a) - cost_at(b)) / (2 * kH);
                       }
                       return g;
                     }};
    // Multi-start over a coarse grid: the surrogate may be non-convex.
    SmoothNlpResult best;
    best.objective = 1e300;
    for (double s0 : {0.1, 0.5, 0.9}) {
      const SmoothNlpResult r =
          MinimizeSmooth(f, {}, std::vector<double>(nz, 0.0), std::vector<double>(nz, 1.0),
                         std::vector<double>(nz, s0));
      if (r.objective < best.objective) best = r;
    }
    // Cost SD from the metric SDs (independent terms, first order).
    auto cost_sd = [&](const std::vector<double>& z) {
      double var = 0.0;
      constexpr double kH = 1e-6;
      for (const auto& [k, s] : surrogates) {
        GaitMetrics m = predicted(z);
        const double base = StabilityCost(m, tc, job.weights, 15.0, {}, {});
        m[k] += kH;
        const double bumped = StabilityCost(m, tc, job.weights, 15.0, {}, {});
        const double sens = (bumped - base) / kH;
        var += std::pow(sens * s.Sd(z), 2);
      }
      return std::sqrt(var);
    };
    // Next trial: most uncertain among near-optimal settings (1-D/2-D grid).
    const double threshold = best.objective + cost_sd(best.u);
    std::vector<double> next = best.u;
    double next_sd = -1.0;
    const int grid = nz == 1 ? 101 : 21;
    std::vector<int> idx(nz, 0);
    while (true) {
      std::vector<double> z(nz);
      for (size_t i = 0; i < nz; ++i) z[i] = static_cast<double>(idx[i]) / (grid - 1);
      if (cost_at(z) <= threshold) {
        const double sd = cost_sd(z);
        if (sd > next_sd) {
          next_sd = sd;
          next = z;
        }
      }
      size_t k = 0;
      while (k < nz && ++idx[k] == grid) idx[k++] = 0;
      if (k == nz) break;
    }
    const std::vector<double> x_opt = unscale(best.u);
    const std::vector<double> x_next = unscale(next);
    const ControllerSetting opt_setting = SettingFromVector(job, x_opt);

    json run;
    run["terrains"] = json::array({terrain});
    json optimum;
    for (size_t i = 0; i < n; ++i) optimum[job.variables[i].name] = x_opt[i];
    run["optimum"] = optimum;
    json suggestion;
    for (size_t i = 0; i < n; ++i) suggestion[job.variables[i].name] = x_next[i];
    run["next_trial_suggestion"] = suggestion;
    run["predicted_cost"] = best.objective;
    run["predicted_cost_sd"] = cost_sd(best.u);
    run["ipopt_status"] = best.status_text;
    run["ipopt_converged"] = best.converged;
    json predicted_metrics;
    for (const auto& [k, s] : surrogates) {
      predicted_metrics[k] = {{"mean", s.Mean(best.u)}, {"sd", s.Sd(best.u)}, {"degree", s.degree()}};
    }
    run["predicted_metrics"] = predicted_metrics;
    run["baseline_tc"] = tc;
    json costs;
    costs["tuned"] = best.objective;
    costs["tc"] = StabilityCost(tc, tc, job.weights, 0.0, {}, {});
    for (const Loaded* l : ac) {
      const ControllerSetting s = SettingFromVector(job, l->trial.x);
      GaitMetrics m;
      for (const auto& [k, v] : l->trial.samples) m[k] = SampleMean(v);
      const std::string key = "ac" + std::to_string(static_cast<int>(std::lround(s.k_d_nm_per_deg)));
      costs[key] = StabilityCost(m, tc, job.weights, s.k_d_nm_per_deg, {}, {});
    }
    run["cost"] = costs;
    json trials_json = json::array();
    for (const Loaded* l : trials) {
      trials_json.push_back({{"name", l->trial.name}, {"admittance", l->trial.admittance}, {"x", l->trial.x}});
    }
    run["trials"] = trials_json;
    // Replay check on the first AC trial with the tuned parameters.
    const ReplayPrediction replay = ReplayLoggedTrial(
        ac.front()->session, controllers::MakeDefaultParameterBlock(), opt_setting.k_d_nm_per_deg, opt_setting.feedback_gain_k,
        opt_setting.b_d_nms_per_deg);
    run["replay"] = {{"trial", ac.front()->trial.name},
                     {"quasi_stiffness_nm_per_deg", replay.quasi_stiffness_nm_per_deg},
                     {"ankle_angle_min_deg", replay.ankle_angle_min_deg},
                     {"ankle_angle_max_deg", replay.ankle_angle_max_deg},
                     {"peak_motor_speed_mm_per_s", replay.peak_motor_speed_mm_per_s},
                     {"faults", replay.faults}};
    runs.push_back(run);
  }
  json result;
  result["runs"] = runs;
  return result;
}

}  // namespace ankletune::tuning
