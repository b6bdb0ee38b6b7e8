#pragma once
// The cfid subcommands. Each registers its options on the CLI11 app and runs with them; each is
// thin: parse, call the library, print.

#include <CLI/CLI.hpp>

namespace cfid::app {

void AddCompileCommand(CLI::App& app);
void AddInspectCommand(CLI::App& app);
void AddIdentifyCommand(CLI::App& app);

}  // namespace cfid::app
