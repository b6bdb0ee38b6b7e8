#include "cfid/common/error.hpp"

#include <sstream>

namespace cfid::internal {

void ThrowInternalError(const char* condition, const char* file, int line) {
  std::ostringstream out;
  out << "internal error: " << condition << " failed at " << file << ":" << line;
  throw InternalError(out.str());
}

}  // namespace cfid::internal
