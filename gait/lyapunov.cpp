#include "gait/lyapunov.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <thread>

#include "datasets/input_error.h"
#include "gait/rosenstein.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;

std::string Range(double a, double b) { return std::to_string(a) + ":" + std::to_string(b); }

DivergenceSummary SummariseDivergence(const std::vector<LyapunovResult>& windows,
                                      const LyapunovOptions& o) {
  DivergenceSummary s;
  const size_t n = windows.front().divergence.size();
  const double w = static_cast<double>(windows.size());
  s.time_strides.resize(n);
  s.mean_ln_distance.assign(n, 0.0);
  s.sd_ln_distance.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    s.time_strides[i] = static_cast<double>(i) / o.samples_per_stride;
    double sum = 0.0;
    for (const LyapunovResult& r : windows) sum += r.divergence[i];
    const double mean = sum / w;
    double ss = 0.0;
    for (const LyapunovResult& r : windows) ss += (r.divergence[i] - mean) * (r.divergence[i] - mean);
    const bool finite = std::isfinite(mean);
    s.mean_ln_distance[i] = finite ? mean : std::nan("");
    s.sd_ln_distance[i] = !finite ? std::nan("") : windows.size() > 1 ? std::sqrt(ss / (w - 1.0)) : 0.0;
  }
  // Every window's fit succeeded on its own curve, so the mean curve is
  // finite over both ranges.
  DivergenceCurve mean;
  mean.mean_log_distance = s.mean_ln_distance;
  mean.samples_per_stride = o.samples_per_stride;
  auto fit = [&](double from, double to) {
    const LineFit line = FitDivergenceLine(mean, from, to);
    RangeFit f;
    f.from_strides = from;
    f.to_strides = to;
    f.slope = line.slope;
    f.intercept = line.intercept;
    return f;
  };
  s.short_fit = fit(o.short_from, o.short_to);
  s.long_fit = fit(o.long_from, o.long_to);
  return s;
}

}  // namespace

bool LyapunovOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(samples_per_stride >= 2.0)) {
    return fail("samples per stride " + std::to_string(samples_per_stride) + " must be ≥ 2");
  }
  if (delay && *delay == 0) return fail("delay must be ≥ 1 sample");
  if (dim && (*dim == 0 || *dim > 30)) return fail("dimension " + std::to_string(*dim) + " outside [1, 30]");
  if (!ami.IsValid(error) || !fnn.IsValid(error)) return false;
  if (!(short_from >= 0.0 && short_to > short_from)) return fail("short fit range " + Range(short_from, short_to) + " must satisfy 0 ≤ A < B");
  if (!(long_from >= 0.0 && long_to > long_from)) return fail("long fit range " + Range(long_from, long_to) + " must satisfy 0 ≤ A < B");
  if (short_to > tracked_strides || long_to > tracked_strides) {
    return fail("fit ranges reach stride " + std::to_string(std::max(short_to, long_to)) +
                " but only " + std::to_string(tracked_strides) + " strides are tracked");
  }
  return true;
}

LyapunovResult ComputeLyapunov(const std::vector<double>& x, const LyapunovOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("lyapunov: " + error);
  LyapunovResult r;
  r.n_points = x.size();
  if (options.delay) {
    r.delay = *options.delay;
    r.delay_auto = false;
  } else {
    AmiOptions ami = options.ami;
    // A delay beyond one stride would be no delay embedding of a gait cycle.
    if (ami.max_lag == 0) {
      ami.max_lag = std::min(x.size() / 4, static_cast<size_t>(std::lround(2.0 * options.samples_per_stride)));
    }
    AmiDelay a = FirstMinimumDelay(x, ami);
    r.delay = a.delay;
    r.ami = std::move(a.ami);
  }
  if (options.dim) {
    r.dim = *options.dim;
    r.dim_auto = false;
  } else {
    FnnResult f = FalseNearestNeighbours(x, r.delay, options.fnn);
    r.dim = f.dim;
    r.fnn_fraction = std::move(f.fraction);
  }
  DivergenceOptions d;
  d.dim = r.dim;
  d.delay = r.delay;
  d.samples_per_stride = options.samples_per_stride;
  d.tracked_strides = options.tracked_strides;
  d.exclusion_samples = options.exclusion_samples;
  DivergenceCurve curve = RosensteinDivergence(x, d);
  r.n_pairs = curve.n_pairs;
  r.lambda_s = FitDivergenceSlope(curve, options.short_from, options.short_to);
  r.lambda_l = FitDivergenceSlope(curve, options.long_from, options.long_to);
  r.divergence = std::move(curve.mean_log_distance);
  return r;
}

bool WindowOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (window_strides < 1) return fail("window must hold ≥ 1 stride");
  if (n_windows < 1) return fail("need ≥ 1 window");
  if (step_strides < 1) return fail("window step must be ≥ 1 stride");
  if (min_window_strides < 1) return fail("minimum window must be ≥ 1 stride");
  if (threads < 1) return fail("threads must be ≥ 1");
  return true;
}

WindowedLyapunov ComputeWindowedLyapunov(const std::vector<double>& x, size_t n_strides,
                                         const LyapunovOptions& options,
                                         const WindowOptions& windows) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("lyapunov: " + error);
  if (!windows.IsValid(&error)) throw InputError("lyapunov windows: " + error);
  const double sps_d = options.samples_per_stride;
  const size_t sps = static_cast<size_t>(std::lround(sps_d));
  if (std::fabs(sps_d - static_cast<double>(sps)) > 0.0) {
    throw InputError("lyapunov windows: samples per stride must be a whole number, got " +
                     std::to_string(sps_d));
  }
  if (x.size() != n_strides * sps) {
    throw InputError("lyapunov windows: " + std::to_string(x.size()) + " samples for " +
                     std::to_string(n_strides) + " strides × " + std::to_string(sps) +
                     " samples per stride");
  }
  WindowedLyapunov out;
  out.n_strides = n_strides;
  size_t first_stride = 0, n_win = windows.n_windows, win = windows.window_strides;
  if (n_strides >= windows.strides_needed()) {
    first_stride = n_strides - windows.strides_needed();
  } else if (n_strides >= windows.window_strides) {
    n_win = (n_strides - windows.window_strides) / windows.step_strides + 1;
    first_stride = n_strides - (windows.window_strides + (n_win - 1) * windows.step_strides);
    out.reduction = std::to_string(n_strides) + " strides: " + std::to_string(n_win) +
                    " windows of " + std::to_string(win) + " instead of " +
                    std::to_string(windows.n_windows);
  } else if (n_strides >= windows.min_window_strides) {
    n_win = 1;
    win = n_strides;
    out.reduction = std::to_string(n_strides) + " strides: one window of " +
                    std::to_string(n_strides) + " strides instead of " +
                    std::to_string(windows.n_windows) + " of " +
                    std::to_string(windows.window_strides);
  } else {
    throw InputError("lyapunov windows: " + std::to_string(n_strides) +
                     " strides, at least " + std::to_string(windows.min_window_strides) +
                     " needed (" + std::to_string(windows.strides_needed()) + " for " +
                     std::to_string(windows.n_windows) + " windows of " +
                     std::to_string(windows.window_strides) + ")");
  }
  out.window_strides = win;

  LyapunovOptions window_options = options;
  bool delay_auto = !options.delay, dim_auto = !options.dim;
  if (!windows.embedding_per_window && (delay_auto || dim_auto)) try {
    const size_t begin = first_stride * sps;
    const size_t end = (first_stride + (n_win - 1) * windows.step_strides + win) * sps;
    const std::vector<double> covered(x.begin() + static_cast<long>(begin),
                                      x.begin() + static_cast<long>(end));
    if (delay_auto) {
      AmiOptions ami = options.ami;
      if (ami.max_lag == 0) {
        ami.max_lag = std::min(covered.size() / 4, static_cast<size_t>(std::lround(2.0 * sps_d)));
      }
      AmiDelay a = FirstMinimumDelay(covered, ami);
      window_options.delay = a.delay;
      out.ami = std::move(a.ami);
    }
    if (dim_auto) {
      FnnResult f = FalseNearestNeighbours(covered, *window_options.delay, options.fnn);
      window_options.dim = f.dim;
      out.fnn_fraction = std::move(f.fraction);
    }
  } catch (const InputError& e) {
    // E.g. a NaN in one window: let each window choose (and fail) alone.
    window_options = options;
    out.ami.clear();
    out.fnn_fraction.clear();
    out.reduction += std::string(out.reduction.empty() ? "" : "; ") +
                     "τ and d chosen per window (" + e.what() + ")";
  }

  std::vector<LyapunovResult> results(n_win);
  std::vector<std::string> failures(n_win);
  auto run = [&](size_t w) {
    const size_t start = (first_stride + w * windows.step_strides) * sps;
    const std::vector<double> segment(x.begin() + static_cast<long>(start),
                                      x.begin() + static_cast<long>(start + win * sps));
    try {
      results[w] = ComputeLyapunov(segment, window_options);
      results[w].delay_auto = delay_auto;
      results[w].dim_auto = dim_auto;
    } catch (const std::exception& e) {
      failures[w] = e.what();
    }
  };
  const unsigned n_threads = std::min<unsigned>(windows.threads, static_cast<unsigned>(n_win));
  if (n_threads <= 1) {
    for (size_t w = 0; w < n_win; ++w) run(w);
  } else {
    // Windows are independent; interleave them over the workers.
    std::vector<std::thread> workers;
    for (unsigned t = 0; t < n_threads; ++t) {
      workers.emplace_back([&, t] {
        for (size_t w = t; w < n_win; w += n_threads) run(w);
      });
    }
    for (auto& th : workers) th.join();
  }

  std::vector<double> delay, dim, ls, ll;
  for (size_t w = 0; w < n_win; ++w) {
    const size_t s0 = first_stride + w * windows.step_strides;
    if (!failures[w].empty()) {
      out.skipped.push_back("window " + std::to_string(w) + " (strides " + std::to_string(s0) +
                            "-" + std::to_string(s0 + win - 1) + "): " + failures[w]);
      continue;
    }
    out.window_start_stride.push_back(s0);
    delay.push_back(static_cast<double>(results[w].delay));
    dim.push_back(static_cast<double>(results[w].dim));
    ls.push_back(results[w].lambda_s);
    ll.push_back(results[w].lambda_l);
    out.windows.push_back(std::move(results[w]));
  }
  if (out.windows.empty()) {
    throw InputError("lyapunov windows: every window failed; first: " + out.skipped.front());
  }
  out.delay = ComputeMeanSd(delay, "delay");
  out.dim = ComputeMeanSd(dim, "dimension");
  out.lambda_s = ComputeMeanSd(ls, "lambda_s");
  out.lambda_l = ComputeMeanSd(ll, "lambda_l");
  out.divergence = SummariseDivergence(out.windows, options);
  return out;
}

}  // namespace ankletune::gait
