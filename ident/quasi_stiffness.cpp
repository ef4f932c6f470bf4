// Robust local-linear quasi-stiffness with a bootstrap over strides
// (see quasi_stiffness.h).
#include "ident/quasi_stiffness.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "datasets/units.h"

namespace ankletune::ident {
namespace {

constexpr size_t kStancePoints = 101;

std::vector<double> MeanOf(const std::vector<std::vector<double>>& rows,
                           const std::vector<size_t>& pick) {
  std::vector<double> mean(kStancePoints, 0.0);
  std::vector<size_t> count(kStancePoints, 0);
  for (size_t r : pick) {
    const std::vector<double>& row = rows[r];
    for (size_t p = 0; p < kStancePoints; ++p) {
      if (std::isfinite(row[p])) {
        mean[p] += row[p];
        ++count[p];
      }
    }
  }
  for (size_t p = 0; p < kStancePoints; ++p) {
    mean[p] = count[p] ? mean[p] / static_cast<double>(count[p]) : std::nan("");
  }
  return mean;
}

// Weighted least-squares slope of y on x; NaN when x does not vary.
double WeightedSlope(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& w, double* intercept) {
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    sw += w[i];
    sx += w[i] * x[i];
    sy += w[i] * y[i];
  }
  if (!(sw > 0.0)) return std::nan("");
  const double mx = sx / sw, my = sy / sw;
  double sxx = 0.0, sxy = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxx += w[i] * (x[i] - mx) * (x[i] - mx);
    sxy += w[i] * (x[i] - mx) * (y[i] - my);
  }
  // A window where the angle is flat to 1e-6 rad has no measurable slope.
  if (!(sxx > 1e-12 * sw)) return std::nan("");
  const double k = sxy / sxx;
  *intercept = my - k * mx;
  return k;
}

double Percentile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double MeanFinite(const std::vector<double>& v) {
  double s = 0.0;
  size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n ? s / static_cast<double>(n) : std::nan("");
}

}  // namespace

bool QuasiStiffnessOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  if (!(window_start_pct >= 0 && window_start_pct < window_end_pct && window_end_pct <= 100))
    m << "window " << window_start_pct << "-" << window_end_pct
      << " % stance; expected 0 <= start < end <= 100";
  else if (!(summary_pct >= window_start_pct && summary_pct <= window_end_pct))
    m << "summary_pct = " << summary_pct << ", expected inside the window";
  else if (!(half_width_pct >= 1.0 && half_width_pct <= 20.0))
    m << "half_width_pct = " << half_width_pct << ", expected in [1, 20]";
  else if (!(ci_level > 0.0 && ci_level < 1.0))
    m << "ci_level = " << ci_level << ", expected in (0, 1)";
  else if (huber_iterations < 0 || !(huber_k > 0.0))
    m << "huber_iterations >= 0 and huber_k > 0 expected";
  if (m.str().empty()) return true;
  if (error) *error = m.str();
  return false;
}

std::vector<double> LocalSlopes(const std::vector<double>& q, const std::vector<double>& m,
                                const QuasiStiffnessOptions& o) {
  std::vector<double> slopes;
  const double h = o.half_width_pct + 1.0;  // tricube support: end points keep weight
  std::vector<double> x, y, w0, w, r;
  for (int p = o.window_start_pct; p <= o.window_end_pct; ++p) {
    x.clear();
    y.clear();
    w0.clear();
    const int lo = std::max(0, p - static_cast<int>(std::floor(o.half_width_pct)));
    const int hi = std::min(100, p + static_cast<int>(std::floor(o.half_width_pct)));
    for (int j = lo; j <= hi; ++j) {
      const auto jj = static_cast<size_t>(j);
      if (!std::isfinite(q[jj]) || !std::isfinite(m[jj])) continue;
      const double d = std::abs(j - p) / h;
      const double t = 1.0 - d * d * d;
      x.push_back(q[jj]);
      y.push_back(m[jj]);
      w0.push_back(t * t * t);
    }
    double a = 0.0;
    double k = x.size() >= 3 ? WeightedSlope(x, y, w0, &a) : std::nan("");
    w = w0;
    for (int it = 0; it < o.huber_iterations && std::isfinite(k); ++it) {
      r.resize(x.size());
      for (size_t i = 0; i < x.size(); ++i) r[i] = std::abs(y[i] - a - k * x[i]);
      std::vector<double> sorted = r;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                       sorted.end());
      const double scale = 1.4826 * sorted[sorted.size() / 2];
      if (!(scale > 1e-9)) break;  // residuals already ~0: the line is exact
      const double c = o.huber_k * scale;
      for (size_t i = 0; i < x.size(); ++i) w[i] = w0[i] * (r[i] <= c ? 1.0 : c / r[i]);
      const double k_new = WeightedSlope(x, y, w, &a);
      if (!std::isfinite(k_new)) break;
      k = k_new;
    }
    slopes.push_back(k);
  }
  return slopes;
}

QuasiStiffnessResult EstimateQuasiStiffness(const std::vector<std::vector<double>>& angle_rad,
                                            const std::vector<std::vector<double>>& moment_nm,
                                            const QuasiStiffnessOptions& o,
                                            std::optional<double> k_d_nm_per_rad) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("quasi-stiffness options: " + why);
  if (angle_rad.empty() || angle_rad.size() != moment_nm.size()) {
    std::ostringstream m;
    m << "quasi-stiffness: " << angle_rad.size() << " angle and " << moment_nm.size()
      << " moment strides; expected the same non-zero number";
    throw std::invalid_argument(m.str());
  }
  for (size_t i = 0; i < angle_rad.size(); ++i) {
    if (angle_rad[i].size() != kStancePoints || moment_nm[i].size() != kStancePoints) {
      throw std::invalid_argument("quasi-stiffness: stride " + std::to_string(i) +
                                  " is not 101 points over stance");
    }
  }
  QuasiStiffnessResult r;
  r.options = o;
  r.n_strides = angle_rad.size();
  r.k_d_nm_per_rad = k_d_nm_per_rad;
  std::vector<size_t> all(angle_rad.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  r.mean_angle_rad = MeanOf(angle_rad, all);
  r.mean_moment_nm = MeanOf(moment_nm, all);
  r.value_nm_per_rad = LocalSlopes(r.mean_angle_rad, r.mean_moment_nm, o);
  for (int p = o.window_start_pct; p <= o.window_end_pct; ++p) r.stance_pct.push_back(p);
  const auto summary_index = static_cast<size_t>(o.summary_pct - o.window_start_pct);
  r.at_60pct_nm_per_rad = r.value_nm_per_rad[summary_index];
  r.mean_20_85_nm_per_rad = MeanFinite(r.value_nm_per_rad);

  // Percentile bootstrap over strides.
  const size_t bins = r.value_nm_per_rad.size();
  std::vector<std::vector<double>> boot(bins);
  std::vector<double> boot_mean;
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<size_t> pick(0, all.size() - 1);
  std::vector<size_t> sample(all.size());
  for (size_t b = 0; b < o.bootstrap_samples; ++b) {
    for (size_t& s : sample) s = pick(rng);
    const std::vector<double> k =
        LocalSlopes(MeanOf(angle_rad, sample), MeanOf(moment_nm, sample), o);
    for (size_t i = 0; i < bins; ++i) boot[i].push_back(k[i]);
    boot_mean.push_back(MeanFinite(k));
  }
  const double lo_q = 0.5 * (1.0 - o.ci_level), hi_q = 1.0 - lo_q;
  for (size_t i = 0; i < bins; ++i) {
    const bool have = o.bootstrap_samples > 0;
    r.ci_low_nm_per_rad.push_back(have ? Percentile(boot[i], lo_q) : std::nan(""));
    r.ci_high_nm_per_rad.push_back(have ? Percentile(boot[i], hi_q) : std::nan(""));
  }
  r.at_60pct_ci_low = r.ci_low_nm_per_rad[summary_index];
  r.at_60pct_ci_high = r.ci_high_nm_per_rad[summary_index];
  r.mean_20_85_ci_low = o.bootstrap_samples ? Percentile(boot_mean, lo_q) : std::nan("");
  r.mean_20_85_ci_high = o.bootstrap_samples ? Percentile(boot_mean, hi_q) : std::nan("");

  if (k_d_nm_per_rad) {
    r.tracking_error_at_60pct_nm_per_rad = r.at_60pct_nm_per_rad - *k_d_nm_per_rad;
    double s2 = 0.0;
    size_t n = 0;
    for (double k : r.value_nm_per_rad) {
      if (std::isfinite(k)) {
        s2 += (k - *k_d_nm_per_rad) * (k - *k_d_nm_per_rad);
        ++n;
      }
    }
    r.tracking_rms_nm_per_rad = n ? std::sqrt(s2 / static_cast<double>(n)) : std::nan("");
  }
  return r;
}

nlohmann::json ToJson(const QuasiStiffnessResult& r) {
  using datasets::units::NmPerRadToNmPerDeg;
  using nlohmann::json;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  auto deg = [&](double v) { return num(NmPerRadToNmPerDeg(v)); };
  json j;
  j["computed"] = true;
  j["units"] = "N·m/deg";
  j["method"] = "robust local-linear fit of the mean moment-angle curve (tricube, ±" +
                std::to_string(static_cast<int>(r.options.half_width_pct)) +
                " % stance, Huber IRLS); percentile bootstrap over strides";
  j["n_strides"] = r.n_strides;
  j["bootstrap_samples"] = r.options.bootstrap_samples;
  j["ci_level"] = r.options.ci_level;
  j["window_pct"] = {r.options.window_start_pct, r.options.window_end_pct};
  j["at_60pct_stance_nm_per_deg"] = deg(r.at_60pct_nm_per_rad);
  j["at_60pct_stance_ci_nm_per_deg"] = {deg(r.at_60pct_ci_low), deg(r.at_60pct_ci_high)};
  j["mean_20_85_nm_per_deg"] = deg(r.mean_20_85_nm_per_rad);
  j["mean_20_85_ci_nm_per_deg"] = {deg(r.mean_20_85_ci_low), deg(r.mean_20_85_ci_high)};
  json curve = json::array();
  for (size_t i = 0; i < r.stance_pct.size(); ++i) {
    curve.push_back({{"stance_pct", r.stance_pct[i]},
                     {"value", deg(r.value_nm_per_rad[i])},
                     {"ci_low", deg(r.ci_low_nm_per_rad[i])},
                     {"ci_high", deg(r.ci_high_nm_per_rad[i])}});
  }
  j["curve"] = curve;
  json mc;
  mc["stance_pct"] = json::array();
  mc["ankle_angle_deg"] = json::array();
  mc["ankle_moment_nm"] = json::array();
  for (size_t p = 0; p < r.mean_angle_rad.size(); ++p) {
    mc["stance_pct"].push_back(p);
    mc["ankle_angle_deg"].push_back(num(datasets::units::RadToDeg(r.mean_angle_rad[p])));
    mc["ankle_moment_nm"].push_back(num(r.mean_moment_nm[p]));
  }
  j["moment_angle_curve"] = mc;
  if (r.k_d_nm_per_rad) {
    j["k_d_nm_per_deg"] = deg(*r.k_d_nm_per_rad);
    j["tracking"] = {
        {"error_at_60pct_nm_per_deg", deg(r.tracking_error_at_60pct_nm_per_rad)},
        {"relative_error_at_60pct",
         num(r.tracking_error_at_60pct_nm_per_rad / *r.k_d_nm_per_rad)},
        {"rms_20_85_nm_per_deg", deg(r.tracking_rms_nm_per_rad)}};
  } else {
    j["k_d_nm_per_deg"] = nullptr;
    j["tracking"] = nullptr;
  }
  return j;
}

gait::QuasiStiffnessEstimator MakeQuasiStiffnessEstimator(const QuasiStiffnessOptions& options) {
  return [options](const gait::StanceCurves& curves) {
    return ToJson(EstimateQuasiStiffness(curves.angle_rad, curves.moment_nm, options,
                                         curves.k_d_nm_per_rad));
  };
}

}  // namespace ankletune::ident
