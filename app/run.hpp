#pragma once
// The whole cfid command line, callable in-process: main() is this, and so is the command-line
// fuzz target (fuzz/cli_fuzzer.cpp).

namespace cfid::app {

/// Parses `argv` (argv[0] is the program name) and runs the subcommand it names.
/// @return the exit status: 0 on success, 2 on any bad input or usage (after one line
///   `cfid: error: ...` on stderr), 3 on an internal error (a bug).
int Run(int argc, char** argv);

}  // namespace cfid::app
