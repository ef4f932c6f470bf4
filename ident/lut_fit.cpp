// The LUT fitting pipeline (see lut_fit.h).
#include "ident/lut_fit.h"

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "controllers/lut.h"
#include "datasets/content_hash.h"
#include "datasets/input_error.h"
#include "datasets/units.h"
#include "ident/lut_inversion.h"

namespace ankletune::ident {
namespace {

using controllers::AxisNode;
using controllers::Lut1d;
using controllers::Lut2d;
using controllers::LutAxis;
using datasets::InputError;
using datasets::SweepBranch;
namespace units = datasets::units;

struct Samples {
  std::vector<double> x, q, m;
};

controllers::LutAxis MakeAxis(double lo, double hi, int count) {
  LutAxis a{};
  a.min = static_cast<float>(lo);
  a.step = static_cast<float>((hi - lo) / (count - 1));
  a.count = static_cast<uint16_t>(count);
  a.reserved = 0;
  return a;
}

double Node(const LutAxis& a, int i) { return static_cast<double>(AxisNode(a, i)); }
double Step(const LutAxis& a) { return static_cast<double>(a.step); }

__attribute__((format(printf, 1, 2))) std::string Format(const char* fmt, ...) {
  char buf[256];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

}  // namespace

bool LutFitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  auto nodes_ok = [](int n) { return n >= 4 && n <= controllers::kLutMaxNodes; };
  if (!nodes_ok(grid_x) || !nodes_ok(grid_y))
    return fail("grid " + std::to_string(grid_x) + "x" + std::to_string(grid_y) +
                " out of range (each axis 4.." + std::to_string(controllers::kLutMaxNodes) + ")");
  for (int n : {lut2_nodes, lut3_angle_nodes, lut3_moment_nodes})
    if (n != 0 && (n < 2 || n > controllers::kLutMaxNodes))
      return fail("LUT2/LUT3 node counts must be 0 or 2.." +
                  std::to_string(controllers::kLutMaxNodes));
  if (fixed_smoothness_weight < 0.0 && smoothness_weights.empty())
    return fail("no smoothness weights to cross-validate");
  if (cv_folds < 2) return fail("cv_folds must be >= 2, got " + std::to_string(cv_folds));
  if (coverage_min_samples < 1) return fail("coverage_min_samples must be >= 1");
  if (!(min_samples_per_control_point >= 1.0))
    return fail("min_samples_per_control_point must be >= 1");
  if (!(non_monotone_tolerance >= 0.0)) return fail("non_monotone_tolerance must be >= 0");
  if (max_iterations < 1 || num_threads < 1) return fail("max_iterations, num_threads must be >= 1");
  return true;
}

LutFitResult FitLut(const std::vector<datasets::CalibrationSweep>& sweeps,
                    const LutFitOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw InputError("fit-lut options: " + error);
  if (sweeps.empty()) throw InputError("fit-lut: no calibration sweep given");
  auto progress = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };

  LutFitResult result;
  LutFitReport& rep = result.report;
  rep.robust_loss = RobustLossName(options.robust);

  // 1. Samples and branches.
  Samples all, loading, unloading;
  for (const auto& sweep : sweeps) {
    LutInput input;
    input.path = sweep.source;
    input.rows = sweep.size();
    std::error_code ec;
    if (!sweep.source.empty() && std::filesystem::is_regular_file(sweep.source, ec))
      input.fnv1a64 = datasets::HashFileFnv1a64(sweep.source);
    result.inputs.push_back(input);
    const size_t n = sweep.size();
    if (sweep.motor_position_m.size() != n || sweep.ankle_angle_rad.size() != n ||
        sweep.moment_nm.size() != n)
      throw InputError(sweep.source + ": sweep columns differ in length");
    auto valid = [&](size_t i) {
      return std::isfinite(sweep.motor_position_m[i]) && std::isfinite(sweep.ankle_angle_rad[i]) &&
             std::isfinite(sweep.moment_nm[i]);
    };
    for (size_t i = 0; i < n; ++i) {
      if (!valid(i)) {
        ++rep.n_nan_rows;
        continue;
      }
      const double x = sweep.motor_position_m[i], q = sweep.ankle_angle_rad[i],
                   m = sweep.moment_nm[i];
      all.x.push_back(x);
      all.q.push_back(q);
      all.m.push_back(m);
      SweepBranch b = i < sweep.branch.size() ? sweep.branch[i] : SweepBranch::kUnknown;
      if (b == SweepBranch::kUnknown) {
        // Motion direction from the neighbouring valid samples.
        size_t lo = i, hi = i;
        if (i > 0 && valid(i - 1)) lo = i - 1;
        if (i + 1 < n && valid(i + 1)) hi = i + 1;
        const double dx = sweep.motor_position_m[hi] - sweep.motor_position_m[lo];
        b = dx > 0.0 ? SweepBranch::kLoading : dx < 0.0 ? SweepBranch::kUnloading
                                                        : SweepBranch::kUnknown;
      }
      for (Samples* s : {&loading, &unloading}) {
        const bool wanted = b == SweepBranch::kUnknown ||
                            (s == &loading ? b == SweepBranch::kLoading
                                           : b == SweepBranch::kUnloading);
        if (!wanted) continue;
        s->x.push_back(x);
        s->q.push_back(q);
        s->m.push_back(m);
      }
    }
  }
  rep.n_samples = all.x.size();
  const size_t n_cp = static_cast<size_t>(options.grid_x) * options.grid_y;
  const auto min_samples = static_cast<size_t>(std::ceil(options.min_samples_per_control_point * n_cp));
  if (rep.n_samples < min_samples) {
    throw InputError("fit-lut: too few samples for the grid: " + std::to_string(rep.n_samples) +
                     " valid samples (" + std::to_string(rep.n_nan_rows) +
                     " NaN rows skipped), a " + std::to_string(options.grid_x) + "x" +
                     std::to_string(options.grid_y) + " grid needs >= " +
                     std::to_string(min_samples) + "; use a smaller --grid or more data");
  }

  // 2. Domain.
  auto extent = [](const std::vector<double>& v, double given_lo, double given_hi) {
    double lo = *std::min_element(v.begin(), v.end());
    double hi = *std::max_element(v.begin(), v.end());
    if (std::isfinite(given_lo)) lo = given_lo;
    if (std::isfinite(given_hi)) hi = given_hi;
    return std::pair<double, double>(lo, hi);
  };
  const auto [x_lo, x_hi] = extent(all.x, options.motor_min_m, options.motor_max_m);
  const auto [q_lo, q_hi] = extent(all.q, options.angle_min_rad, options.angle_max_rad);
  if (!(x_hi - x_lo > 1e-9)) {
    throw InputError("fit-lut: the motor position domain has zero width (" +
                     Format("%.6g .. %.6g mm", units::MToMm(x_lo), units::MToMm(x_hi)) +
                     "); the sweep must move the motor");
  }
  if (!(q_hi - q_lo > 1e-9)) {
    throw InputError("fit-lut: the ankle angle domain has zero width (" +
                     Format("%.6g .. %.6g deg", units::RadToDeg(q_lo), units::RadToDeg(q_hi)) +
                     "); the sweep must move the ankle");
  }

  // LUT1 grid = control-point grid over the domain.
  result.lut1.x = MakeAxis(x_lo, x_hi, options.grid_x);
  result.lut1.y = MakeAxis(q_lo, q_hi, options.grid_y);
  const LutAxis& ax = result.lut1.x;
  const LutAxis& ay = result.lut1.y;
  std::vector<std::array<double, 2>> nodes;
  for (int i = 0; i < ax.count; ++i)
    for (int j = 0; j < ay.count; ++j) nodes.push_back({Node(ax, i), Node(ay, j)});

  // 3. Fits.
  SurfaceFitOptions fo;
  fo.nx = options.grid_x;
  fo.ny = options.grid_y;
  fo.x_min = x_lo;
  fo.x_max = x_hi;
  fo.y_min = q_lo;
  fo.y_max = q_hi;
  fo.loss = options.robust;
  fo.smoothness_weights = options.smoothness_weights;
  fo.fixed_smoothness_weight = options.fixed_smoothness_weight;
  fo.cv_folds = options.cv_folds;
  fo.max_iterations = options.max_iterations;
  fo.num_threads = options.num_threads;
  fo.verbose = options.verbose;
  fo.seed = options.seed;
  const bool split = loading.x.size() >= min_samples && unloading.x.size() >= min_samples &&
                     loading.x.size() < rep.n_samples && unloading.x.size() < rep.n_samples;
  rep.has_branches = split;
  const Samples* sets[2] = {&all, nullptr};
  size_t n_sets = 1;
  if (split) {
    sets[0] = &loading;
    sets[1] = &unloading;
    n_sets = 2;
    rep.n_loading = loading.x.size();
    rep.n_unloading = unloading.x.size();
  }
  std::vector<SurfaceFitResult> fits;
  for (size_t k = 0; k < n_sets; ++k) {
    const std::string name = !split ? "all samples" : k == 0 ? "loading branch" : "unloading branch";
    fo.progress = [&, name](const std::string& line) { progress(name + ": " + line); };
    progress("fitting " + name + " (" + std::to_string(sets[k]->x.size()) + " samples, " +
             std::to_string(fo.nx) + "x" + std::to_string(fo.ny) + " control points)");
    fits.push_back(FitSurface(sets[k]->x, sets[k]->q, sets[k]->m, fo, nodes));
  }

  // Coverage of the LUT1 nodes: samples within one spacing on both axes.
  std::vector<int> counts(nodes.size(), 0);
  for (size_t s = 0; s < all.x.size(); ++s) {
    const double u = (all.x[s] - Node(ax, 0)) / Step(ax), v = (all.q[s] - Node(ay, 0)) / Step(ay);
    const int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(v));
    for (int i = i0; i <= i0 + 1; ++i)
      for (int j = j0; j <= j0 + 1; ++j)
        if (i >= 0 && i < ax.count && j >= 0 && j < ay.count) ++counts[i * ay.count + j];
  }
  result.lut1_covered.resize(nodes.size());
  for (size_t k = 0; k < nodes.size(); ++k) {
    result.lut1_covered[k] = counts[k] >= options.coverage_min_samples ? 1 : 0;
    rep.n_covered_nodes += result.lut1_covered[k];
  }
  if (rep.n_covered_nodes == 0) throw InputError("fit-lut: no LUT1 node is covered by data");

  // Non-monotone data: the unconstrained fit decreases in x where data are.
  {
    std::vector<double> slopes;
    for (const auto& f : fits)
      for (size_t k = 0; k < nodes.size(); ++k)
        if (result.lut1_covered[k]) slopes.push_back(f.unconstrained.DerivativeX(nodes[k][0], nodes[k][1]));
    const double median = Median(slopes);
    size_t worst = 0;
    for (size_t k = 1; k < slopes.size(); ++k)
      if (slopes[k] < slopes[worst]) worst = k;
    if (!(median > 0.0) || slopes[worst] < -options.non_monotone_tolerance * median) {
      throw InputError(
          "fit-lut: the sweep data make the moment non-monotone in motor position: dM/dx = " +
          Format("%.4g N·m/mm (median %.4g N·m/mm)", slopes[worst] * 1e-3, median * 1e-3) +
          " where > 0 is required (more motor travel, more moment); LUT3 cannot be inverted. "
          "Check the sign of the motor position and moment columns.");
    }
  }

  // 4. Exported surface and LUT1.
  const size_t n_nodes = nodes.size();
  result.lut1_std_err_nm.resize(n_nodes);
  if (split) {
    result.branches = {fits[0].surface, fits[1].surface};
    const int which = static_cast<int>(options.branch_export);
    if (which == 0) {
      result.surface = fits[0].surface;
      auto& c = result.surface.control_points();
      const auto& c1 = fits[1].surface.control_points();
      for (size_t p = 0; p < c.size(); ++p) c[p] = 0.5 * (c[p] + c1[p]);
      for (size_t k = 0; k < n_nodes; ++k)
        result.lut1_std_err_nm[k] = static_cast<float>(
            0.5 * std::hypot(fits[0].std_err_nm[k], fits[1].std_err_nm[k]));
    } else {
      result.surface = fits[which - 1].surface;
      for (size_t k = 0; k < n_nodes; ++k)
        result.lut1_std_err_nm[k] = static_cast<float>(fits[which - 1].std_err_nm[k]);
    }
    double sum = 0.0, worst = 0.0;
    for (size_t k = 0; k < n_nodes; ++k) {
      if (!result.lut1_covered[k]) continue;
      const double gap = fits[0].surface.Evaluate(nodes[k][0], nodes[k][1]) -
                         fits[1].surface.Evaluate(nodes[k][0], nodes[k][1]);
      sum += gap;
      worst = std::max(worst, std::abs(gap));
    }
    rep.hysteresis_gap_nm = sum / static_cast<double>(rep.n_covered_nodes);
    rep.hysteresis_gap_max_nm = worst;
  } else {
    result.surface = fits[0].surface;
    for (size_t k = 0; k < n_nodes; ++k)
      result.lut1_std_err_nm[k] = static_cast<float>(fits[0].std_err_nm[k]);
  }
  const BsplineSurface& s = result.surface;
  for (size_t k = 0; k < n_nodes; ++k)
    result.lut1.values[k] = static_cast<float>(s.Evaluate(nodes[k][0], nodes[k][1]));

  // Fit statistics (pooled over the branch fits).
  {
    double sse = 0.0, sae = 0.0, cv_sq = 0.0;
    size_t inliers = 0;
    for (const auto& f : fits) {
      for (double r : f.residuals_nm) {
        if (std::abs(r) > kOutlierScale * f.robust_scale_nm) continue;
        sse += r * r;
        sae += std::abs(r);
        ++inliers;
      }
      rep.n_outliers += f.n_outliers;
      rep.ceres_iterations += f.ceres_iterations;
      cv_sq += f.cv_rms_nm * f.cv_rms_nm;
      rep.robust_scale_nm = std::max(rep.robust_scale_nm, f.robust_scale_nm);
      if (!f.ceres_usable) throw InputError("fit-lut: Ceres found no usable solution: " + f.ceres_report);
      rep.ceres_report += f.ceres_report + "\n";
    }
    rep.rms_nm = inliers > 0 ? std::sqrt(sse / inliers) : 0.0;
    rep.mae_nm = inliers > 0 ? sae / inliers : 0.0;
    rep.cv_rms_nm = std::sqrt(cv_sq / fits.size());
    rep.smoothness_weight = fits[0].smoothness_weight;
    rep.cv_curve = fits[0].cv_curve;
  }

  // Minimum slope over covered nodes and the centres of covered cells.
  {
    double min_slope = std::numeric_limits<double>::infinity();
    for (int i = 0; i < ax.count; ++i) {
      for (int j = 0; j < ay.count; ++j) {
        if (!result.lut1_covered[i * ay.count + j]) continue;
        min_slope = std::min(min_slope, s.DerivativeX(Node(ax, i), Node(ay, j)));
        if (i + 1 < ax.count && j + 1 < ay.count && result.lut1_covered[(i + 1) * ay.count + j] &&
            result.lut1_covered[i * ay.count + j + 1] &&
            result.lut1_covered[(i + 1) * ay.count + j + 1]) {
          min_slope = std::min(min_slope, s.DerivativeX(Node(ax, i) + 0.5 * Step(ax),
                                                        Node(ay, j) + 0.5 * Step(ay)));
        }
      }
    }
    rep.min_dM_dx_nm_per_m = min_slope;
  }
  progress(Format("LUT1 done: %.0f covered nodes, min dM/dx %.4g N·m/mm",
                  static_cast<double>(rep.n_covered_nodes), rep.min_dM_dx_nm_per_m * 1e-3));

  // 5. LUT2: q_u(x), S(x, q_u) = 0.
  const int n2 = options.lut2_nodes > 0 ? options.lut2_nodes : options.grid_x;
  result.lut2.x = MakeAxis(x_lo, x_hi, n2);
  result.lut2_extrapolated.assign(n2, 0);
  for (int i = 0; i < n2; ++i) {
    const double x = Node(result.lut2.x, i);
    const InversionResult r = SolveUnloadedAngle(s, x, q_lo, q_hi);
    result.lut2.values[i] = static_cast<float>(r.value);
    result.lut2_extrapolated[i] = r.extrapolated || !r.converged ? 1 : 0;
    if (!result.lut2_extrapolated[i])
      rep.lut2_max_err_nm = std::max(
          rep.lut2_max_err_nm, std::abs(s.Evaluate(x, static_cast<double>(result.lut2.values[i]))));
  }

  // 6. LUT3: x(q, M) over the angle domain and the moments S takes where
  // data are.
  double m_lo = std::numeric_limits<double>::infinity(), m_hi = -m_lo;
  for (size_t k = 0; k < n_nodes; ++k) {
    if (!result.lut1_covered[k]) continue;
    m_lo = std::min(m_lo, static_cast<double>(result.lut1.values[k]));
    m_hi = std::max(m_hi, static_cast<double>(result.lut1.values[k]));
  }
  if (!(m_hi > m_lo)) throw InputError("fit-lut: the fitted moment has zero range over the data");
  const int n3q = options.lut3_angle_nodes > 0 ? options.lut3_angle_nodes : options.grid_y;
  const int n3m = options.lut3_moment_nodes > 0 ? options.lut3_moment_nodes : options.grid_x;
  result.lut3.x = MakeAxis(q_lo, q_hi, n3q);
  result.lut3.y = MakeAxis(m_lo, m_hi, n3m);
  result.lut3_extrapolated.assign(static_cast<size_t>(n3q) * n3m, 0);
  for (int i = 0; i < n3q; ++i) {
    for (int j = 0; j < n3m; ++j) {
      const double q = Node(result.lut3.x, i), m = Node(result.lut3.y, j);
      const InversionResult r = SolveMotorPosition(s, q, m, x_lo, x_hi);
      result.lut3.values[i * n3m + j] = static_cast<float>(r.value);
      result.lut3_extrapolated[i * n3m + j] = r.extrapolated || !r.converged ? 1 : 0;
    }
  }
  // Round trip through the device's interpolation, nodes and cell centres.
  auto in_range = [&](int i, int j) { return !result.lut3_extrapolated[i * n3m + j]; };
  for (int i = 0; i < n3q; ++i) {
    for (int j = 0; j < n3m; ++j) {
      if (!in_range(i, j)) continue;
      const double q = Node(result.lut3.x, i), m = Node(result.lut3.y, j);
      const double x = static_cast<double>(result.lut3.values[i * n3m + j]);
      rep.lut3_node_max_err_nm = std::max(rep.lut3_node_max_err_nm, std::abs(s.Evaluate(x, q) - m));
      if (i + 1 < n3q && j + 1 < n3m && in_range(i + 1, j) && in_range(i, j + 1) &&
          in_range(i + 1, j + 1)) {
        const float qc = static_cast<float>(q + 0.5 * Step(result.lut3.x));
        const float mc = static_cast<float>(m + 0.5 * Step(result.lut3.y));
        const auto e = controllers::Evaluate(result.lut3, qc, mc, controllers::Interpolation::kCubic);
        rep.inversion_max_err_nm =
            std::max(rep.inversion_max_err_nm,
                     std::abs(s.Evaluate(static_cast<double>(e.value), static_cast<double>(qc)) -
                              static_cast<double>(mc)));
      }
    }
  }
  rep.inversion_max_err_nm = std::max(rep.inversion_max_err_nm, rep.lut3_node_max_err_nm);
  rep.fit_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  progress(Format("LUT2/LUT3 done: round trip max %.3g N·m; total %.3f s", rep.inversion_max_err_nm,
                  rep.fit_time_s));
  return result;
}

}  // namespace ankletune::ident
