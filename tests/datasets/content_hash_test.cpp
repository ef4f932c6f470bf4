// FNV-1a 64 against the published test vectors (Fowler/Noll/Vo reference
// implementation, test_fnv.c: "", "a", "foobar").
#include "datasets/content_hash.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"

namespace ankletune::datasets {
namespace {

TEST(ContentHash, PublishedVectors) {
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(Fnv1a64Hex("a"), "af63dc4c8601ec8c");
}

TEST(ContentHash, FileHashIsTheHashOfItsBytes) {
  const auto path = std::filesystem::temp_directory_path() / ("hash_test_" + std::to_string(::getpid()));
  WriteFileAtomic(path, "foobar");
  EXPECT_EQ(HashFileFnv1a64(path), "85944171f73967e8");
  std::filesystem::remove(path);
  EXPECT_THROW(HashFileFnv1a64(path), InputError);
}

}  // namespace
}  // namespace ankletune::datasets
