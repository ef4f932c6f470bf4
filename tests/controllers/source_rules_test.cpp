// The embedded rules, checked on the sources themselves: controllers/
// includes only the C++ standard library and its own headers, and contains
// none of the tokens the firmware build forbids (throw, malloc, new,
// Eigen, ceres).
#include <dirent.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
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

std::string Read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(SourceRules, OnlyStandardAndOwnHeaders) {
  const std::set<std::string> standard = {
      "algorithm", "array",   "atomic",  "cassert",   "cfloat",      "climits", "cmath",
      "cstddef",   "cstdint", "cstdio",  "cstdlib",   "cstring",     "initializer_list",
      "limits",    "type_traits", "utility", "iterator", "numeric",    "new"};
  const std::regex include_re(R"re(#\s*include\s*([<"])([^>"]+)[>"])re");
  const std::vector<std::string> files = ControllerSources();
  ASSERT_GT(files.size(), 10u);
  for (const std::string& path : files) {
    const std::string text = Read(path);
    for (std::sregex_iterator it(text.begin(), text.end(), include_re), end; it != end; ++it) {
      const std::string kind = (*it)[1];
      const std::string header = (*it)[2];
      if (kind == "\"") {
        EXPECT_EQ(header.rfind("controllers/", 0), 0u) << path << " includes \"" << header << "\"";
      } else {
        EXPECT_TRUE(standard.count(header) == 1) << path << " includes <" << header << ">";
      }
    }
  }
}

TEST(SourceRules, NoForbiddenTokens) {
  // Same pattern as the documented grep: throw|malloc|new |Eigen|ceres.
  const std::regex forbidden(R"(throw|malloc|new |Eigen|ceres)");
  for (const std::string& path : ControllerSources()) {
    std::ifstream f(path);
    std::string line;
    int n = 0;
    while (std::getline(f, line)) {
      ++n;
      EXPECT_FALSE(std::regex_search(line, forbidden)) << path << ":" << n << ": " << line;
    }
  }
}

}  // namespace
