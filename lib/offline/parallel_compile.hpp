#pragma once
// CompileLibrary on several worker processes. Private to lib/.

#include <vector>

#include "cfid/model/contact.hpp"
#include "cfid/offline/library.hpp"

namespace cfid::internal {

/// CompileLibrary(hypotheses, options) on `options.jobs` forked worker processes: each compiles
/// the formations it is handed, one at a time in file order as workers come free, into a
/// FormationShare, sends them back in the library file's formation records, then decides the
/// nesting's pairs whose outer cone is one of its own. Results are placed by file index, so the
/// library is the one a single process compiles.
/// @pre CheckCompileInput(hypotheses, options) passed, `options.jobs > 1`
/// @throws cfid::Error as CompileLibrary (the first failing formation in file order); a worker
///   that dies is reported as an internal error (std::runtime_error).
[[nodiscard]] Library CompileInProcesses(const std::vector<ContactFormation>& hypotheses,
                                         const CompileOptions& options);

}  // namespace cfid::internal
