#include "gait/ami.h"

#include <algorithm>
#include <cmath>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;

std::vector<int> BinIndices(const std::vector<double>& x, int bins) {
  if (x.size() < 4) {
    throw InputError("AMI: series of " + std::to_string(x.size()) + " samples is too short");
  }
  double lo = x[0], hi = x[0];
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw InputError("AMI: sample " + std::to_string(i) + " is not finite");
    }
    lo = std::min(lo, x[i]);
    hi = std::max(hi, x[i]);
  }
  if (!(hi > lo)) throw InputError("AMI: the series is constant (" + std::to_string(lo) + ")");
  std::vector<int> b(x.size());
  const double scale = static_cast<double>(bins) / (hi - lo);
  for (size_t i = 0; i < x.size(); ++i) {
    b[i] = std::min(bins - 1, static_cast<int>((x[i] - lo) * scale));
  }
  return b;
}

// Mutual information at one lag, reusing the caller's count buffers.
double MutualInformation(const std::vector<int>& b, size_t lag, int bins,
                         std::vector<double>* joint, std::vector<double>* pa,
                         std::vector<double>* pb) {
  std::fill(joint->begin(), joint->end(), 0.0);
  std::fill(pa->begin(), pa->end(), 0.0);
  std::fill(pb->begin(), pb->end(), 0.0);
  const size_t pairs = b.size() - lag;
  for (size_t n = 0; n < pairs; ++n) {
    const int i = b[n], j = b[n + lag];
    (*joint)[static_cast<size_t>(i * bins + j)] += 1.0;
    (*pa)[static_cast<size_t>(i)] += 1.0;
    (*pb)[static_cast<size_t>(j)] += 1.0;
  }
  const double total = static_cast<double>(pairs);
  double mi = 0.0;
  for (int i = 0; i < bins; ++i) {
    if ((*pa)[static_cast<size_t>(i)] == 0.0) continue;
    for (int j = 0; j < bins; ++j) {
      const double c = (*joint)[static_cast<size_t>(i * bins + j)];
      if (c == 0.0) continue;
      // p_ij ln(p_ij / (p_i p_j)) with counts: c/T · ln(c·T / (a·b)).
      mi += c * std::log(c * total / ((*pa)[static_cast<size_t>(i)] *
                                      (*pb)[static_cast<size_t>(j)]));
    }
  }
  return mi / total;
}

}  // namespace

bool AmiOptions::IsValid(std::string* error) const {
  if (bins < 2 || bins > 1024) {
    if (error) *error = "AMI bins " + std::to_string(bins) + " outside [2, 1024]";
    return false;
  }
  return true;
}

std::vector<double> AverageMutualInformation(const std::vector<double>& x, size_t max_lag,
                                             int bins) {
  AmiOptions o;
  o.bins = bins;
  std::string error;
  if (!o.IsValid(&error)) throw InputError(error);
  const std::vector<int> b = BinIndices(x, bins);
  if (max_lag >= x.size()) {
    throw InputError("AMI: maximum lag " + std::to_string(max_lag) + " ≥ series length " +
                     std::to_string(x.size()));
  }
  const size_t nb = static_cast<size_t>(bins);
  std::vector<double> joint(nb * nb), pa(nb), pb(nb);
  std::vector<double> out(max_lag + 1);
  for (size_t lag = 0; lag <= max_lag; ++lag) out[lag] = MutualInformation(b, lag, bins, &joint, &pa, &pb);
  return out;
}

AmiDelay FirstMinimumDelay(const std::vector<double>& x, const AmiOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  const std::vector<int> b = BinIndices(x, options.bins);
  const size_t max_lag = options.max_lag == 0 ? x.size() / 4 : options.max_lag;
  if (max_lag + 1 >= x.size()) {
    throw InputError("AMI: maximum lag " + std::to_string(max_lag) +
                     " needs more than the series' " + std::to_string(x.size()) + " samples");
  }
  const size_t nb = static_cast<size_t>(options.bins);
  std::vector<double> joint(nb * nb), pa(nb), pb(nb);
  AmiDelay out;
  out.ami.push_back(MutualInformation(b, 0, options.bins, &joint, &pa, &pb));
  out.ami.push_back(MutualInformation(b, 1, options.bins, &joint, &pa, &pb));
  // A plateau (equal values, common on noise-free periodic data whose
  // histogram repeats exactly) counts as a minimum only if the curve rises
  // after it; `start` is the first lag of the current plateau.
  size_t start = 1;
  for (size_t lag = 1; lag < max_lag; ++lag) {
    out.ami.push_back(MutualInformation(b, lag + 1, options.bins, &joint, &pa, &pb));
    if (out.ami[lag + 1] == out.ami[lag]) continue;
    if (out.ami[start - 1] > out.ami[start] && out.ami[lag] < out.ami[lag + 1]) {
      out.delay = start;
      return out;
    }
    start = lag + 1;
  }
  throw InputError("AMI: no local minimum of the mutual information up to lag " +
                   std::to_string(max_lag) + " (fix the delay instead)");
}

}  // namespace ankletune::gait
