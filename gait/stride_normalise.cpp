#include "gait/stride_normalise.h"

#include <cmath>
#include <string>

#include "datasets/input_error.h"
#include "gait/signal.h"

namespace ankletune::gait {

using datasets::InputError;

const char* TimeNormalisationName(TimeNormalisation n) {
  return n == TimeNormalisation::kRun ? "run" : "stride";
}

TimeNormalisation ParseTimeNormalisation(const std::string& name, const std::string& where) {
  if (name == "run") return TimeNormalisation::kRun;
  if (name == "stride") return TimeNormalisation::kPerStride;
  throw InputError(where + ": '" + name + "' is neither 'run' nor 'stride'");
}

namespace {

void CheckInputs(const std::vector<double>& time_s, const std::vector<double>& x,
                 const std::vector<double>& boundaries_s, size_t samples_per_stride) {
  if (time_s.size() != x.size() || time_s.size() < 2) {
    throw InputError("stride normalisation: " + std::to_string(time_s.size()) + " times for " +
                     std::to_string(x.size()) + " samples");
  }
  if (samples_per_stride < 2) throw InputError("stride normalisation: need ≥ 2 samples per stride");
  if (boundaries_s.size() < 2) throw InputError("stride normalisation: need ≥ 1 stride (2 foot strikes)");
  for (size_t k = 0; k < boundaries_s.size(); ++k) {
    if (k > 0 && !(boundaries_s[k] > boundaries_s[k - 1])) {
      throw InputError("stride normalisation: foot strikes not increasing at " +
                       std::to_string(boundaries_s[k]) + " s");
    }
  }
  if (boundaries_s.front() < time_s.front() || boundaries_s.back() > time_s.back()) {
    throw InputError("stride normalisation: strides " + std::to_string(boundaries_s.front()) +
                     "-" + std::to_string(boundaries_s.back()) + " s outside the recording " +
                     std::to_string(time_s.front()) + "-" + std::to_string(time_s.back()) + " s");
  }
}

}  // namespace

std::vector<double> NormaliseRun(const std::vector<double>& time_s, const std::vector<double>& x,
                                 const std::vector<double>& boundaries_s, size_t samples_per_stride) {
  CheckInputs(time_s, x, boundaries_s, samples_per_stride);
  const size_t n = (boundaries_s.size() - 1) * samples_per_stride;
  const double start = boundaries_s.front(), span = boundaries_s.back() - start;
  std::vector<double> t(n);
  for (size_t j = 0; j < n; ++j) t[j] = start + span * static_cast<double>(j) / static_cast<double>(n);
  return ResampleLinear(time_s, x, t);
}

std::vector<double> NormaliseStrides(const std::vector<double>& time_s, const std::vector<double>& x,
                                     const std::vector<double>& boundaries_s,
                                     size_t samples_per_stride) {
  CheckInputs(time_s, x, boundaries_s, samples_per_stride);
  std::vector<double> t;
  t.reserve((boundaries_s.size() - 1) * samples_per_stride);
  for (size_t k = 0; k + 1 < boundaries_s.size(); ++k) {
    const double start = boundaries_s[k], span = boundaries_s[k + 1] - start;
    for (size_t j = 0; j < samples_per_stride; ++j) {
      t.push_back(start + span * static_cast<double>(j) / static_cast<double>(samples_per_stride));
    }
  }
  return ResampleLinear(time_s, x, t);
}

std::vector<double> ResampleStrideSeries(const std::vector<double>& x, size_t n) {
  if (x.empty() || n == 0) throw InputError("stride resampling: empty series or target");
  std::vector<double> out(n);
  const double scale = static_cast<double>(x.size()) / static_cast<double>(n);
  for (size_t i = 0; i < n; ++i) {
    const double pos = scale * static_cast<double>(i);
    const auto lo = static_cast<size_t>(pos);
    if (lo + 1 >= x.size()) {
      out[i] = x.back();
      continue;
    }
    const double w = pos - static_cast<double>(lo);
    out[i] = w == 0.0 ? x[lo] : x[lo] + w * (x[lo + 1] - x[lo]);
  }
  return out;
}

std::vector<double> LongestContiguousRun(const std::vector<Stride>& strides) {
  // Contiguous when a stride starts within a microsecond of the previous end.
  constexpr double kJoinTolerance_s = 1e-6;
  size_t best_start = 0, best_len = 0, start = 0, len = 0;
  for (size_t i = 0; i < strides.size(); ++i) {
    if (!strides[i].kept) {
      len = 0;
      continue;
    }
    if (len > 0 && std::fabs(strides[i].start_s - strides[i - 1].end_s) <= kJoinTolerance_s) {
      ++len;
    } else {
      start = i;
      len = 1;
    }
    if (len >= best_len) {
      best_len = len;
      best_start = start;
    }
  }
  std::vector<double> boundaries;
  if (best_len == 0) return boundaries;
  for (size_t i = best_start; i < best_start + best_len; ++i) boundaries.push_back(strides[i].start_s);
  boundaries.push_back(strides[best_start + best_len - 1].end_s);
  return boundaries;
}

}  // namespace ankletune::gait
