// `ankletune diff A B`: what changed between two parameter sets (any
// formats), field by field with units; tables as counts and the largest
// change. Prints "no differences" when the sets are the same.
#include <cstdio>
#include <memory>
#include <string>

#include "app/command.h"
#include "deploy/parameter_report.h"
#include "deploy/parameter_set.h"

namespace ankletune::app {
namespace {

struct DiffArgs {
  std::string a;
  std::string b;
};

void Setup(CLI::App& root) {
  auto args = std::make_shared<DiffArgs>();
  CLI::App* cmd = root.add_subcommand("diff", "List what changed between two parameter sets");
  cmd->add_option("a", args->a, "old parameter set")->required();
  cmd->add_option("b", args->b, "new parameter set")->required();
  cmd->callback([args] {
    const deploy::ParameterSet a = deploy::ReadParameterSet(args->a);
    const deploy::ParameterSet b = deploy::ReadParameterSet(args->b);
    const std::vector<std::string> lines = deploy::DiffParameterSets(a, b);
    std::printf("--- %s\n+++ %s\n", args->a.c_str(), args->b.c_str());
    if (lines.empty()) std::printf("no differences\n");
    for (const std::string& l : lines) std::printf("%s\n", l.c_str());
  });
}

static CommandRegistrar reg("diff", &Setup);

}  // namespace
}  // namespace ankletune::app
