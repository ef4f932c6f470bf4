// The common random numbers a tuning run (or one noise stream of the
// optimiser comparison) evaluates every candidate with, drawn from a key
// rather than a fixed list:
//
//   seed_k = 1000 + (SplitMix64_k(key ⊕ 0x7475) mod 2^20),   k = 0, 1, …  (repeats skipped)
//
// SplitMix64 as in Steele, Lea & Flood 2014 (the generator DrawFreshSeeds
// uses, on a different salt). Every tuning seed lies in [1000, 1000 + 2^20),
// the range DrawFreshSeeds never draws from, so a re-measurement on fresh
// seeds never meets a seed the search saw. The first k seeds of a longer
// draw are the draw of k seeds: noise-adaptive seeds continue the list.
#pragma once

#include <cstdint>
#include <vector>

namespace ankletune::tuning {

inline constexpr uint64_t kTuningSeedLow = 1000;
inline constexpr uint64_t kTuningSeedSpan = 1ull << 20;

// One step of SplitMix64 (Steele, Lea & Flood 2014): advances `state` by the
// golden-ratio increment and returns its mixed value.
inline uint64_t SplitMix64Next(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Seeds `first` … `first + count − 1` of the key's list.
std::vector<uint64_t> DrawTuningSeeds(uint64_t key, int count, int first = 0);

}  // namespace ankletune::tuning
