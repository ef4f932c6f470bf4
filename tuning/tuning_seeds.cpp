#include "tuning/tuning_seeds.h"

#include <set>

namespace ankletune::tuning {

std::vector<uint64_t> DrawTuningSeeds(uint64_t key, int count, int first) {
  std::vector<uint64_t> out;
  std::set<uint64_t> seen;
  uint64_t state = key ^ 0x7475ull;  // "tu": not the fresh seeds' stream
  while (static_cast<int>(seen.size()) < first + count) {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    const uint64_t seed = kTuningSeedLow + z % kTuningSeedSpan;
    if (!seen.insert(seed).second) continue;
    if (static_cast<int>(seen.size()) > first) out.push_back(seed);
  }
  return out;
}

}  // namespace ankletune::tuning
