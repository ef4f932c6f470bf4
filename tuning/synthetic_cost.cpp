#include "tuning/synthetic_cost.h"

#include <cstring>
#include <random>
#include <stdexcept>

namespace ankletune::tuning {

CostFunction MakeSyntheticCost(const SyntheticCostOptions& o) {
  const size_t n = o.optimum.size();
  if (n == 0 || o.range.size() != n || o.curvature.size() != n) {
    throw std::invalid_argument("synthetic cost: optimum, range and curvature sizes differ");
  }
  return [o, n](const std::vector<double>& x, const std::vector<uint64_t>& seeds) {
    if (x.size() != n) throw std::invalid_argument("synthetic cost: wrong number of variables");
    Evaluation e;
    double f = 0.0;
    std::vector<double> z(n);
    for (size_t i = 0; i < n; ++i) {
      z[i] = (x[i] - o.optimum[i]) / o.range[i];
      f += o.curvature[i] * z[i] * z[i];
    }
    if (n >= 2) f += o.cross * z[0] * z[1];
    e.metrics["noise_free_cost"] = f;
    double noise = 0.0;
    for (uint64_t seed : seeds) {
      std::seed_seq seq{seed, static_cast<uint64_t>(n)};
      std::vector<uint32_t> words(1);
      seq.generate(words.begin(), words.end());
      uint64_t h = words[0];
      for (double v : x) {
        uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
      }
      std::mt19937_64 rng(h);
      std::normal_distribution<double> normal(0.0, 1.0);
      noise += normal(rng);
    }
    if (!seeds.empty()) noise /= static_cast<double>(seeds.size());
    e.cost = f + o.noise_sd * noise;
    return e;
  };
}

}  // namespace ankletune::tuning
