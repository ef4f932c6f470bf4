#include "tuning/synthetic_cost.h"

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

namespace ankletune::tuning {
namespace {

constexpr int kFourierFeatures = 128;

std::mt19937_64 SeededGenerator(uint64_t seed, uint64_t salt) {
  std::seed_seq seq{seed, salt};
  std::vector<uint32_t> words(2);
  seq.generate(words.begin(), words.end());
  return std::mt19937_64((static_cast<uint64_t>(words[0]) << 32) | words[1]);
}

double HashDraw(const std::vector<double>& z, uint64_t seed) {
  std::seed_seq seq{seed, static_cast<uint64_t>(z.size())};
  std::vector<uint32_t> words(1);
  seq.generate(words.begin(), words.end());
  uint64_t h = words[0];
  for (double v : z) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = (h ^ bits) * 1099511628211ull;
  }
  std::mt19937_64 rng(h);
  std::normal_distribution<double> normal(0.0, 1.0);
  return normal(rng);
}

double FieldDraw(const std::vector<double>& z, uint64_t seed, double correlation) {
  // The field's features depend on the seed and the dimension only, so
  // every point of one seed sees the same field.
  std::mt19937_64 rng = SeededGenerator(seed, 0x5eedf1e1dULL + z.size());
  std::normal_distribution<double> normal(0.0, 1.0 / correlation);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  double sum = 0.0;
  for (int k = 0; k < kFourierFeatures; ++k) {
    double arg = 0.0;
    for (double zi : z) arg += normal(rng) * zi;
    sum += std::cos(arg + phase(rng));
  }
  return std::sqrt(2.0 / kFourierFeatures) * sum;
}

}  // namespace

double SyntheticNoise(const std::vector<double>& z, const std::vector<uint64_t>& seeds,
                      double correlation) {
  if (seeds.empty()) return 0.0;
  double noise = 0.0;
  for (uint64_t seed : seeds) {
    noise += correlation > 0 ? FieldDraw(z, seed, correlation) : HashDraw(z, seed);
  }
  return noise / static_cast<double>(seeds.size());
}

CostFunction MakeSyntheticCost(const SyntheticCostOptions& o) {
  const size_t n = o.optimum.size();
  if (n == 0 || o.range.size() != n || o.curvature.size() != n) {
    throw std::invalid_argument("synthetic cost: optimum, range and curvature sizes differ");
  }
  if (!(o.noise_correlation >= 0)) {
    throw std::invalid_argument("synthetic cost: noise_correlation must be >= 0");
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
    // Hash noise keys on x itself (bit for bit, as before); the field on z.
    const double noise =
        SyntheticNoise(o.noise_correlation > 0 ? z : x, seeds, o.noise_correlation);
    e.cost = f + o.noise_sd * noise;
    return e;
  };
}

}  // namespace ankletune::tuning
