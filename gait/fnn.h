// Embedding dimension d from the fraction of false nearest neighbours.
//
// Kennel, Brown & Abarbanel, Phys. Rev. A 45 (1992) 3403, as the paper uses it
// (via Rhodes & Morari 1997). For each d, every point s_d(n) (n such that
// x(n + dτ) exists) gets its nearest neighbour s_d(r) (|r − n| > theiler) at
// distance R_d; the pair is false when adding the (d + 1)-th coordinate
// separates it:
//   criterion 1: |x(n + dτ) − x(r + dτ)| / R_d > r_tol
//   criterion 2: R_{d+1} / R_A > a_tol,  R_A = SD of the series
// Pairs with R_d = 0 (repeated points) carry no information and are skipped.
// d = the smallest dimension whose false fraction is below `threshold`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ankletune::gait {

struct FnnOptions {
  size_t max_dim = 10;
  double r_tol = 15.0;      // Kennel's R_tol (10-15 in the paper that defines it)
  double a_tol = 2.0;       // Kennel's A_tol
  double threshold = 0.01;  // false fraction accepted as "none left"
  size_t theiler = 0;       // temporal exclusion for the neighbour search
  // false: compute every d up to max_dim (the whole curve) before choosing.
  bool stop_at_threshold = true;
  bool IsValid(std::string* error) const;
};

// Asks FalseNearestNeighbours for a by-product: Rosenstein's neighbour
// pairs (gait/rosenstein.h) at the chosen d, found in the same tree walks as
// the FNN neighbours (NeighbourIndex::NearestTwo), so that ComputeLyapunov
// does not search the same embedding twice. Same pairs as
// RosensteinDivergence's own search.
struct DivergencePairsRequest {
  size_t exclusion = 0;        // samples
  size_t tracked_samples = 0;  // M
};

struct FnnResult {
  size_t dim = 0;
  std::vector<double> fraction;  // fraction[k] is for d = k + 1 (up to the chosen d,
                                 // or max_dim without stop_at_threshold)
  // With a DivergencePairsRequest: k(j) for the reference points j = 0 …
  // N − (d − 1)τ − M − 1 at the chosen d (kNoNeighbour: none, or at
  // distance 0); empty when not asked, when the sizes do not allow it, or
  // when the chosen d was not expected (the previous dimension's fraction
  // was above 10× the threshold): the caller then searches itself.
  std::vector<size_t> divergence_pairs;
};

// Throws datasets::InputError on NaN, constant series, a series too short for
// max_dim, or when no d ≤ max_dim falls below the threshold.
FnnResult FalseNearestNeighbours(const std::vector<double>& x, size_t delay,
                                 const FnnOptions& options,
                                 const DivergencePairsRequest* pairs = nullptr);

// The false fraction of one dimension (exposed for tests and diagnostics).
double FalseNeighbourFraction(const std::vector<double>& x, size_t dim, size_t delay,
                              const FnnOptions& options);

}  // namespace ankletune::gait
