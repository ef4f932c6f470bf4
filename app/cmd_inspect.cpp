// `ankletune inspect FILE`: shows a parameter set (json, bin or header) with
// units, its provenance, CRC and the device validator's verdict. A file the
// validator refuses is reported as an error with the reason.
#include <cstdio>
#include <memory>
#include <string>

#include "app/command.h"
#include "datasets/atomic_file.h"
#include "deploy/parameter_report.h"
#include "deploy/parameter_set.h"

namespace ankletune::app {
namespace {

void Setup(CLI::App& root) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = root.add_subcommand("inspect", "Show a parameter set file with units");
  cmd->add_option("file", *path, "parameter set: .json, .bin or generated header")->required();
  cmd->callback([path] {
    const std::string content = datasets::ReadFile(*path);
    const deploy::ParameterFormat format = deploy::DetectParameterFormat(content, *path);
    const deploy::ParameterSet set = deploy::ParseParameterSet(content, *path);
    std::fputs(deploy::DescribeParameterSet(set, *path, format).c_str(), stdout);
  });
}

static CommandRegistrar reg("inspect", &Setup);

}  // namespace
}  // namespace ankletune::app
