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

DivergenceOptions DivergenceFor(size_t dim, size_t delay, const LyapunovOptions& o) {
  DivergenceOptions d;
  d.dim = dim;
  d.delay = delay;
  d.samples_per_stride = o.samples_per_stride;
  d.tracked_strides = o.tracked_strides;
  d.exclusion_samples = o.exclusion_samples;
  return d;
}

// λ_S, λ_L and the curve into r.
void FitCurve(DivergenceCurve curve, const LyapunovOptions& o, LyapunovResult* r) {
  r->n_pairs = curve.n_pairs;
  r->lambda_s = FitDivergenceSlope(curve, o.short_from, o.short_to);
  r->lambda_l = FitDivergenceSlope(curve, o.long_from, o.long_to);
  r->divergence = std::move(curve.mean_log_distance);
}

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
  std::vector<size_t> pairs;
  if (options.dim) {
    r.dim = *options.dim;
    r.dim_auto = false;
  } else {
    // The divergence's neighbour pairs come out of FNN's own walks of the
    // embedding at the chosen d (identical to a separate search).
    DivergencePairsRequest request;
    const DivergenceOptions probe = DivergenceFor(1, r.delay, options);
    request.exclusion = probe.exclusion();
    request.tracked_samples = probe.tracked_samples();
    FnnResult f = FalseNearestNeighbours(x, r.delay, options.fnn, &request);
    r.dim = f.dim;
    r.fnn_fraction = std::move(f.fraction);
    pairs = std::move(f.divergence_pairs);
  }
  const DivergenceOptions d = DivergenceFor(r.dim, r.delay, options);
  FitCurve(pairs.empty() ? RosensteinDivergence(x, d) : RosensteinDivergenceFromPairs(x, d, pairs),
           options, &r);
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

namespace {

void RunWindowsAlone(const std::vector<double>& x, size_t first_stride, size_t n_win, size_t win,
                     size_t sps, const WindowOptions& windows,
                     const LyapunovOptions& window_options, bool delay_auto, bool dim_auto,
                     std::vector<LyapunovResult>* results_out,
                     std::vector<std::string>* failures_out) {
  std::vector<LyapunovResult>& results = *results_out;
  std::vector<std::string>& failures = *failures_out;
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
}

WindowedLyapunov Collect(size_t first_stride, size_t n_win, size_t win,
                         const WindowOptions& windows, const LyapunovOptions& options,
                         std::vector<LyapunovResult> results,
                         const std::vector<std::string>& failures, WindowedLyapunov out) {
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

}  // namespace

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
  if (window_options.delay && window_options.dim) {
    // One embedding for every window: their divergence curves share one
    // neighbour search (gait/rosenstein.h), each equal to the window's own.
    const size_t begin = first_stride * sps;
    const size_t end = (first_stride + (n_win - 1) * windows.step_strides + win) * sps;
    const std::vector<double> covered(x.begin() + static_cast<long>(begin),
                                      x.begin() + static_cast<long>(end));
    std::vector<WindowDivergence> curves = RosensteinDivergenceWindows(
        covered, DivergenceFor(*window_options.dim, *window_options.delay, window_options),
        win * sps, windows.step_strides * sps, n_win, windows.threads);
    for (size_t w = 0; w < n_win; ++w) {
      LyapunovResult& r = results[w];
      r.delay = *window_options.delay;
      r.dim = *window_options.dim;
      r.delay_auto = delay_auto;
      r.dim_auto = dim_auto;
      r.n_points = win * sps;
      if (!curves[w].curve) {
        failures[w] = curves[w].error;
        continue;
      }
      try {
        FitCurve(std::move(*curves[w].curve), window_options, &r);
      } catch (const std::exception& e) {
        failures[w] = e.what();
      }
    }
  } else {
    RunWindowsAlone(x, first_stride, n_win, win, sps, windows, window_options, delay_auto,
                    dim_auto, &results, &failures);
  }
  return Collect(first_stride, n_win, win, windows, options, std::move(results), failures,
                 std::move(out));
}

}  // namespace ankletune::gait
