#include "error_line.hpp"

#include <unistd.h>

#include <cerrno>
#include <string>

namespace cfid::app {

void PrintErrorLine(int exit_status, std::string_view message) {
  std::string line = exit_status == 2 ? "cfid: error: " : "cfid: internal error: ";
  line.append(message);
  line.push_back('\n');
  // A short line to a pipe is written whole (POSIX: up to PIPE_BUF bytes); the loop covers a
  // terminal or file that takes it in parts.
  for (std::size_t written = 0; written < line.size();) {
    const ssize_t n = ::write(STDERR_FILENO, line.data() + written, line.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // stderr is gone; there is nowhere left to report to
    written += static_cast<std::size_t>(n);
  }
}

}  // namespace cfid::app
