// Two-sided Wilcoxon rank-sum test (Mann-Whitney U), as MATLAB's ranksum().
//
// The paper tests MOS differences between controllers with it at α = 0.01
// (Gibbons & Chakraborti, "Nonparametric Statistical Inference", 2014).
// W is the sum of the ranks of the smaller sample (x if equal sizes) in the
// pooled, mid-ranked data. Method, as MATLAB chooses it by default:
//   exact      when min(nx, ny) < 10 and nx + ny < 20: p = 2·min(P(W' ≤ W),
//              P(W' ≥ W)) over all C(n, nx) equally likely rank assignments
//              (tied mid-ranks kept), capped at 1;
//   normal     otherwise: z = (W − E − ½·sign(W − E)) / √V,
//              E = nx(n + 1)/2, V = nx·ny/12 · [(n + 1) − Σ(t³ − t)/(n(n − 1))]
//              (tie correction over tie groups of size t, continuity
//              correction ½), p = 2·Φ(−|z|).
#pragma once

#include <vector>

namespace ankletune::gait {

enum class RankSumMethod { kAuto, kExact, kNormal };

struct RankSumResult {
  double p = 1.0;
  double w = 0.0;        // rank sum of the smaller sample
  double z = 0.0;        // normal statistic (0 for the exact method)
  bool exact = false;
  bool significant = false;  // p < alpha
};

// Throws datasets::InputError if either sample is empty or holds NaN/inf.
RankSumResult RankSum(const std::vector<double>& x, const std::vector<double>& y,
                      double alpha = 0.01, RankSumMethod method = RankSumMethod::kAuto);

}  // namespace ankletune::gait
