// How a subcommand joins the `ankletune` command line.
//
// Each command lives in its own app/cmd_<name>.cpp and registers itself with
// a file-scope CommandRegistrar; main() builds the CLI11 tree from the
// registry. A command's callback throws datasets::InputError (or any
// std::exception) on failure: main prints "ankletune <cmd>: error: <what>"
// and exits 1. Commands that must report another status set ExitCode().
#pragma once

#include <CLI/CLI.hpp>

namespace ankletune::app {

using CommandSetup = void (*)(CLI::App& root);

struct CommandRegistrar {
  CommandRegistrar(const char* name, CommandSetup setup);
};

// Exit status main() returns after a successful parse (default 0).
int& ExitCode();

}  // namespace ankletune::app
