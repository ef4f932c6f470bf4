// Progress bar for pushes (see push_progress.h).
#include "deploy/push_progress.h"

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

namespace ankletune::deploy {

std::function<void(const PushProgress&)> StderrProgressBar() {
  auto last = std::make_shared<std::string>();
  return [last](const PushProgress& p) {
    constexpr int kWidth = 30;
    char line[160];
    if (p.bytes_total == 0) {
      std::snprintf(line, sizeof line, "%s", p.phase);
    } else {
      const int percent = static_cast<int>(100ull * p.bytes_verified / p.bytes_total);
      const int filled = percent * kWidth / 100;
      std::string bar(static_cast<size_t>(filled), '#');
      bar += std::string(static_cast<size_t>(kWidth - filled), '-');
      std::snprintf(line, sizeof line, "[%s] %3d %% %u/%u bytes, transfer %d, %s", bar.c_str(),
                    percent, static_cast<unsigned>(p.bytes_verified),
                    static_cast<unsigned>(p.bytes_total), p.transfer, p.phase);
    }
    if (*last == line) return;
    *last = line;
    std::fprintf(stderr, "\r%-78s", line);
    std::fflush(stderr);
  };
}

void EndProgressLine() { std::fputc('\n', stderr); }

}  // namespace ankletune::deploy
