#pragma once
// The one line by which cfid reports a failure on stderr.

#include <string_view>

namespace cfid::app {

/// Writes `cfid: error: MESSAGE` (exit status 2: bad input or usage) or `cfid: internal error:
/// MESSAGE` (3: a bug) and a newline to stderr in one write(2), so that the line of one of
/// several processes sharing a stderr (mpirun's ranks, mpirun's own notices) is never split by
/// another's output.
void PrintErrorLine(int exit_status, std::string_view message);

}  // namespace cfid::app
