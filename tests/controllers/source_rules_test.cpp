// The embedded rules, checked on the sources themselves: controllers/
// includes only the C++ standard library and its own headers, and contains
// none of the tokens the firmware build forbids (throw, malloc, new,
// Eigen, ceres).
#include <dirent.h>

#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

std::vector<std::string> ControllerSources() {
  const std::string dir = std::string(ANKLETUNE_SOURCE_DIR) + "/controllers";
  std::vector<std::string> files;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      const auto dot = name.rfind('.');
      if (dot == std::string::npos) continue;
      const std::string ext = name.substr(dot);
      if (ext == ".h" || ext == ".cpp") files.push_back(dir + "/" + name);
    }
    closedir(d);
  }
  return files;
}

TEST(SourceRules, OnlyStandardAndOwnHeaders) {
  const std::set<std::string> standard = {
      "algorithm", "array",   "atomic",  "cassert",   "cfloat",      "climits", "cmath",
      "cstddef",   "cstdint", "cstdio",  "cstdlib",   "cstring",     "initializer_list",
      "limits",    "type_traits", "utility", "iterator", "numeric",    "new"};
  const std::vector<std::string> files = ControllerSources();
  ASSERT_GT(files.size(), 10u);
  int includes_seen = 0;
  for (const std::string& path : files) {
    std::ifstream f(path);
    std::string line;
    while (std::getline(f, line)) {
      const size_t hash = line.find_first_not_of(" \t");
      if (hash == std::string::npos || line[hash] != '#') continue;
      const size_t word = line.find_first_not_of(" \t", hash + 1);
      if (word == std::string::npos || line.compare(word, 7, "include") != 0) continue;
      const size_t open = line.find_first_of("<\"", word + 7);
      ASSERT_NE(open, std::string::npos) << path << ": " << line;
      const char close = line[open] == '<' ? '>' : '"';
      const size_t end = line.find(close, open + 1);
      ASSERT_NE(end, std::string::npos) << path << ": " << line;
      const std::string header = line.substr(open + 1, end - open - 1);
      ++includes_seen;
      if (close == '"') {
        EXPECT_EQ(header.rfind("controllers/", 0), 0u) << path << " includes \"" << header << "\"";
      } else {
        EXPECT_TRUE(standard.count(header) == 1) << path << " includes <" << header << ">";
      }
    }
  }
  EXPECT_GT(includes_seen, 30);  // the parser found the folder's includes
}

TEST(SourceRules, NoForbiddenTokens) {
  // Same alternatives as the folder's grep -E pattern.
  const char* const forbidden[] = {"throw", "malloc", "new ", "Eigen", "ceres"};
  for (const std::string& path : ControllerSources()) {
    std::ifstream f(path);
    std::string line;
    int n = 0;
    while (std::getline(f, line)) {
      ++n;
      for (const char* token : forbidden) {
        EXPECT_EQ(line.find(token), std::string::npos) << path << ":" << n << ": " << line;
      }
    }
  }
}

}  // namespace
