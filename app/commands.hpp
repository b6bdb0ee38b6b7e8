#pragma once
// The cfid subcommands. Each registers its options on the CLI11 app and runs with them; each is
// thin: parse, call the library, print.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cfid/online/identify.hpp"
#include "cfid/online/tracker.hpp"

namespace cfid::app {

void AddCompileCommand(CLI::App& app);
void AddInspectCommand(CLI::App& app);
void AddIdentifyCommand(CLI::App& app);
void AddSimulateCommand(CLI::App& app);
void AddEvaluateCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddHypothesizeCommand(CLI::App& app);

/// The identification options identify and evaluate share: --method (into `method`, parsed by
/// WithMethod), --significance, --samples, --seed, --tolerance.
void AddIdentifyOptions(CLI::App& cmd, std::string& method, IdentifyOptions& options);

/// The tracker's options identify and evaluate share: --switch-rate, --jump-share,
/// --outlier-probability and --lag, into `options`, checked (CheckTrackOptions) as they are
/// parsed. Returns them, so that a command can refuse them without its --track.
std::vector<CLI::Option*> AddTrackOptions(CLI::App& cmd, TrackOptions& options);

/// Accepts a seed only as the decimal digits of a 64-bit unsigned number (CLI11 alone would
/// saturate -1 or 2^64 to 2^64 - 1).
[[nodiscard]] CLI::Validator SeedValidator();

/// `options` with the method named `method`.
/// @throws cfid::Error for an unknown method name.
[[nodiscard]] IdentifyOptions WithMethod(IdentifyOptions options, const std::string& method);

}  // namespace cfid::app
