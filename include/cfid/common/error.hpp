#pragma once
/// @file
/// Errors cfid reports, and the two checks that raise them (after Drake's DRAKE_THROW_UNLESS and
/// DRAKE_DEMAND).

#include <stdexcept>
#include <string>

namespace cfid {

/// Bad input from a caller or a file: a malformed hypotheses or sensor file, a corrupt library,
/// an argument of the wrong size. The message is one line and names the source, the field and the
/// problem (for example `hyp.json: hypotheses[2].contacts[0].normal: not unit length (|n| = 1.2)`).
/// The command-line tool prints it after `cfid: error:` and exits with status 2.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A broken internal invariant: a bug in cfid or in a library it calls, never the user's input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace internal {
[[noreturn]] void ThrowInternalError(const char* condition, const char* file, int line);
}  // namespace internal

}  // namespace cfid

/// Throws cfid::Error with `message` unless `condition` holds. For checks of caller input.
#define CFID_THROW_UNLESS(condition, message)                                          \
  do {                                                                                 \
    if (!(condition)) throw ::cfid::Error(message);                                   \
  } while (false)

/// Throws cfid::InternalError unless `condition` holds. For facts that only a bug can break.
#define CFID_DEMAND(condition)                                                        \
  do {                                                                                \
    if (!(condition)) ::cfid::internal::ThrowInternalError(#condition, __FILE__, __LINE__); \
  } while (false)
