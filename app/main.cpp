// The `ankletune` command line: parse, call the library, print.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "ankletune_version.h"
#include "app/command.h"
#include "tuning/mpi_pool.h"

namespace ankletune::app {
namespace {

std::vector<std::pair<std::string, CommandSetup>>& Registry() {
  static std::vector<std::pair<std::string, CommandSetup>> registry;
  return registry;
}

}  // namespace

CommandRegistrar::CommandRegistrar(const char* name, CommandSetup setup) {
  Registry().emplace_back(name, setup);
}

int& ExitCode() {
  static int code = 0;
  return code;
}

}  // namespace ankletune::app

int main(int argc, char** argv) {
  using ankletune::app::Registry;
  CLI::App root{"ankletune: system identification and controller tuning for "
                "powered ankle-foot prostheses on compliant ground"};
  root.set_version_flag("--version", std::string("ankletune ") + ANKLETUNE_VERSION + " (" +
                                         ankletune::tuning::MpiDescription() + ")");
  root.require_subcommand(1);
  auto commands = Registry();
  std::sort(commands.begin(), commands.end());
  for (const auto& [name, setup] : commands) setup(root);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return root.exit(e);
  } catch (const std::exception& e) {
    std::string cmd = "ankletune";
    for (const auto* sub : root.get_subcommands()) cmd += " " + sub->get_name();
    std::fprintf(stderr, "%s: error: %s\n", cmd.c_str(), e.what());
    return 1;
  }
  return ankletune::app::ExitCode();
}
