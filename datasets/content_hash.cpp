// FNV-1a 64-bit content hashes (see content_hash.h).
#include "datasets/content_hash.h"

#include <cstdio>

#include "datasets/atomic_file.h"

namespace ankletune::datasets {

uint64_t Fnv1a64(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string Fnv1a64Hex(std::string_view bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(Fnv1a64(bytes)));
  return buf;
}

std::string HashFileFnv1a64(const std::filesystem::path& path) {
  return Fnv1a64Hex(ReadFile(path));
}

}  // namespace ankletune::datasets
