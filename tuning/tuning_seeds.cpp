#include "tuning/tuning_seeds.h"

#include <set>

namespace ankletune::tuning {

std::vector<uint64_t> DrawTuningSeeds(uint64_t key, int count, int first) {
  std::vector<uint64_t> out;
  std::set<uint64_t> seen;
  uint64_t state = key ^ 0x7475ull;  // "tu": not the fresh seeds' stream
  while (static_cast<int>(seen.size()) < first + count) {
    const uint64_t z = SplitMix64Next(state);
    const uint64_t seed = kTuningSeedLow + z % kTuningSeedSpan;
    if (!seen.insert(seed).second) continue;
    if (static_cast<int>(seen.size()) > first) out.push_back(seed);
  }
  return out;
}

}  // namespace ankletune::tuning
