// The walker's cost noise: the SD over seeds of one rollout's stability cost
// at the TC and at AC20 (K_d 20, K 0.45, B_d 0), on 63 and 25 kN/m, in both
// time normalisations, with λ_L weighted (the default weights) and without
// (the simulated example job's). The reference is the TC's mean over the same
// seeds, as a tuning job's baseline; the regularisation term is left out.
// This is the σ the synthetic comparison problems use
// (tuning/synthetic_problems.h, tuning/README.md).
//
//   tuning_walker_noise_bench [SEEDS=6] [STRIDES=200]     → a Markdown table on stdout
#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "gait/stride_normalise.h"
#include "tuning/sim_rollout.h"
#include "tuning/stability_cost.h"
#include "tuning/tune_job.h"

namespace {

using namespace ankletune;
using namespace ankletune::tuning;

double Sd(const std::vector<double>& v) {
  double mean = 0.0, ss = 0.0;
  for (double x : v) mean += x / v.size();
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (v.size() - 1));
}

}  // namespace

int main(int argc, char** argv) {
  const int n_seeds = argc > 1 ? std::stoi(argv[1]) : 6;
  const int strides = argc > 2 ? std::stoi(argv[2]) : 200;
  if (n_seeds < 2) {
    std::fprintf(stderr, "tuning_walker_noise_bench: SEEDS must be >= 2\n");
    return 2;
  }
  std::printf("| terrain | normalisation | weights | SD TC | SD AC20 | mean AC20 (mean TC) |\n");
  std::printf("|---|---|---|---:|---:|---:|\n");
  for (const char* terrain : {"63", "25"}) {
    for (const auto norm : {gait::TimeNormalisation::kPerStride, gait::TimeNormalisation::kRun}) {
      TuneJob job;
      job.strides = strides;
      job.lyapunov_normalisation = norm;
      const RolloutFunction rollout = MakeSimulatedRollout(job);
      ControllerSetting tc, ac20;
      tc.admittance = false;
      ac20.k_d_nm_per_deg = 20.0;
      std::vector<GaitMetrics> m_tc(n_seeds), m_ac(n_seeds);
      std::atomic<int> next{0};
      auto worker = [&] {
        for (int k = next++; k < 2 * n_seeds; k = next++) {
          const uint64_t seed = 1000 + k % n_seeds;
          if (k < n_seeds) m_tc[k] = rollout(tc, terrain, seed);
          else m_ac[k - n_seeds] = rollout(ac20, terrain, seed);
        }
      };
      std::thread other(worker);
      worker();
      other.join();
      const GaitMetrics ref = AverageMetrics(m_tc);
      for (const bool lambda_l : {true, false}) {
        StabilityWeights w;
        w.regularisation = 0.0;
        if (!lambda_l) w.lambda_l[0] = w.lambda_l[1] = w.lambda_l[2] = 0.0;
        std::vector<double> c_tc, c_ac;
        for (int i = 0; i < n_seeds; ++i) {
          c_tc.push_back(StabilityCost(m_tc[i], ref, w, 15.0, {}, {}));
          c_ac.push_back(StabilityCost(m_ac[i], ref, w, 20.0, {}, {}));
        }
        double mean_ac = 0.0, mean_tc = 0.0;
        for (int i = 0; i < n_seeds; ++i) {
          mean_ac += c_ac[i] / n_seeds;
          mean_tc += c_tc[i] / n_seeds;
        }
        std::printf("| %s kN/m | %s | %s | %.3f | %.3f | %.3f (TC %.3f) |\n", terrain,
                    gait::TimeNormalisationName(norm),
                    lambda_l ? "λ_L weighted" : "λ_L 0", Sd(c_tc), Sd(c_ac), mean_ac, mean_tc);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
