#include "gait/fnn.h"

#include <cmath>

#include "datasets/input_error.h"
#include "gait/embedding.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;

double SeriesSd(const std::vector<double>& x) {
  double mean = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw InputError("FNN: sample " + std::to_string(i) + " is not finite");
    }
    mean += x[i];
  }
  mean /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / static_cast<double>(x.size()));
  if (!(sd > 0.0)) throw InputError("FNN: the series is constant");
  return sd;
}

// `nn` carries each point's neighbour from the previous dimension in (a
// true neighbour usually stays one, so it bounds the search well) and this
// dimension's out.
double Fraction(const std::vector<double>& x, size_t dim, size_t delay, double r_a,
                const FnnOptions& o, std::vector<size_t>* nn,
                const DivergencePairsRequest* pairs = nullptr,
                std::vector<size_t>* pairs_out = nullptr) {
  const size_t span = dim * delay;  // x(n + dτ) must exist
  if (x.size() <= span + o.theiler + 2) {
    throw InputError("FNN: series of " + std::to_string(x.size()) +
                     " samples is too short for d = " + std::to_string(dim + 1) +
                     ", τ = " + std::to_string(delay));
  }
  const size_t count = x.size() - span;
  const Embedding e = DelayEmbed(x, dim, delay);
  const NeighbourIndex index(e, count);
  size_t valid = 0, false_count = 0;
  const double a_limit2 = o.a_tol * o.a_tol * r_a * r_a;
  nn->resize(count, kNoNeighbour);
  // Rosenstein's reference points at this d are the first n_ref of the
  // same embedding (span (d − 1)τ, then M samples tracked).
  size_t n_ref = 0;
  if (pairs_out != nullptr) pairs_out->clear();
  if (pairs != nullptr && x.size() > (dim - 1) * delay + pairs->tracked_samples &&
      x.size() - (dim - 1) * delay - pairs->tracked_samples <= count) {
    n_ref = x.size() - (dim - 1) * delay - pairs->tracked_samples;
    pairs_out->assign(n_ref, kNoNeighbour);
  }
  size_t hint = kNoNeighbour, pair_hint = kNoNeighbour;
  for (size_t n = 0; n < count; ++n) {
    double r2 = 0.0;
    size_t r = kNoNeighbour;
    if (n < n_ref) {
      const NeighbourIndex::Pair both = index.NearestTwo(e.point(n), n, o.theiler, hint, (*nn)[n],
                                                         pairs->exclusion, n_ref, pair_hint);
      r = both.a;
      r2 = both.a_dist2;
      pair_hint = both.b == kNoNeighbour ? kNoNeighbour : both.b + 1;
      if (both.b != kNoNeighbour && both.b_dist2 > 0.0) (*pairs_out)[n] = both.b;
    } else {
      r = index.Nearest(e.point(n), n, o.theiler, &r2, hint, (*nn)[n]);
    }
    (*nn)[n] = r;
    hint = r == kNoNeighbour ? kNoNeighbour : r + 1;
    if (r == kNoNeighbour || !(r2 > 0.0)) continue;
    ++valid;
    const double extra = x[n + span] - x[r + span];
    const bool c1 = extra * extra > o.r_tol * o.r_tol * r2;
    const bool c2 = r2 + extra * extra > a_limit2;
    if (c1 || c2) ++false_count;
  }
  if (valid == 0) throw InputError("FNN: every point coincides with its neighbour");
  return static_cast<double>(false_count) / static_cast<double>(valid);
}

}  // namespace

bool FnnOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (max_dim < 1 || max_dim > 30) return fail("FNN max_dim " + std::to_string(max_dim) + " outside [1, 30]");
  if (!(r_tol > 0.0)) return fail("FNN r_tol " + std::to_string(r_tol) + " must be > 0");
  if (!(a_tol > 0.0)) return fail("FNN a_tol " + std::to_string(a_tol) + " must be > 0");
  if (!(threshold > 0.0 && threshold < 1.0)) {
    return fail("FNN threshold " + std::to_string(threshold) + " outside (0, 1)");
  }
  return true;
}

double FalseNeighbourFraction(const std::vector<double>& x, size_t dim, size_t delay,
                              const FnnOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  if (dim == 0 || delay == 0) throw InputError("FNN: dimension and delay must be ≥ 1");
  std::vector<size_t> nn;
  return Fraction(x, dim, delay, SeriesSd(x), options, &nn);
}

FnnResult FalseNearestNeighbours(const std::vector<double>& x, size_t delay,
                                 const FnnOptions& options, const DivergencePairsRequest* pairs) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  if (delay == 0) throw InputError("FNN: delay must be ≥ 1");
  const double r_a = SeriesSd(x);
  FnnResult out;
  std::vector<size_t> nn;
  std::vector<size_t> candidate_pairs;
  for (size_t d = 1; d <= options.max_dim; ++d) {
    // Pairs only until d is chosen, and only where this d is likely to be
    // it (the previous fraction within 10× of the threshold): the walk for
    // two answers costs more than for one. A wrong guess costs speed only,
    // the divergence then searches on its own.
    const bool likely_chosen =
        !out.fraction.empty() && out.fraction.back() < 10.0 * options.threshold;
    const DivergencePairsRequest* request = out.dim == 0 && likely_chosen ? pairs : nullptr;
    out.fraction.push_back(Fraction(x, d, delay, r_a, options, &nn, request, &candidate_pairs));
    if (out.dim == 0 && out.fraction.back() < options.threshold) {
      out.dim = d;
      if (pairs != nullptr) out.divergence_pairs = std::move(candidate_pairs);
      if (options.stop_at_threshold) return out;
    }
  }
  if (out.dim != 0) return out;
  throw InputError("FNN: the false-neighbour fraction stays above " +
                   std::to_string(options.threshold) + " up to d = " +
                   std::to_string(options.max_dim) + " (last " +
                   std::to_string(out.fraction.back()) + "; fix the dimension instead)");
}

}  // namespace ankletune::gait
