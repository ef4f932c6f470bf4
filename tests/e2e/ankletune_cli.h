// Runs the built `ankletune` binary for the end-to-end tests: its exit code
// and its stdout and stderr together.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace ankletune::test {

inline const std::filesystem::path& AnkletuneBinary() {
  static const std::filesystem::path p = std::filesystem::path(ANKLETUNE_BINARY_DIR) / "app" / "ankletune";
  return p;
}

struct CliResult {
  int exit_code = -1;  // -1: not run or killed by a signal
  std::string output;
};

// `ankletune ARGS 2>&1`; ARGS is passed to the shell as written (quote paths).
inline CliResult RunAnkletune(const std::string& args) {
  CliResult r;
  const std::string cmd = "'" + AnkletuneBinary().string() + "' " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace ankletune::test
