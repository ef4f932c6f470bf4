// Helpers shared by the datasets/ tests: a scratch directory removed at the
// end of the test, and small file edits to make one defect at a time.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

namespace ankletune::datasets::testing {

class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "ankletune_test_";
    if (info) name += std::string(info->test_suite_name()) + "_" + info->name();
    name += "_" + std::to_string(::getpid());
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void WriteText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Replaces the first occurrence of `from`; fails the test if absent.
inline void ReplaceInFile(const std::filesystem::path& p, const std::string& from,
                          const std::string& to) {
  std::string text = ReadText(p);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << "'" << from << "' not in " << p;
  text.replace(at, from.size(), to);
  WriteText(p, text);
}

// The n-th line (1-based) of a file, without its newline.
inline std::string Line(const std::filesystem::path& p, size_t n) {
  std::istringstream in(ReadText(p));
  std::string line;
  for (size_t i = 0; i < n && std::getline(in, line); ++i) {
  }
  return line;
}

// Runs `f`, expects an InputError whose message contains every fragment.
#define EXPECT_INPUT_ERROR(statement, ...)                                        \
  do {                                                                            \
    try {                                                                         \
      statement;                                                                  \
      ADD_FAILURE() << "expected InputError from " #statement;                    \
    } catch (const ::ankletune::datasets::InputError& e) {                        \
      const std::string message = e.what();                                       \
      for (const std::string& fragment : std::initializer_list<std::string>{__VA_ARGS__}) {                         \
        EXPECT_NE(message.find(fragment), std::string::npos)                      \
            << "message '" << message << "' lacks '" << fragment << "'";          \
      }                                                                           \
    }                                                                             \
  } while (0)

}  // namespace ankletune::datasets::testing
