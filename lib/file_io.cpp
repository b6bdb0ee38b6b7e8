#include "file_io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cfid/error.hpp"

namespace cfid::internal {
namespace {

std::string Named(const std::string& what) { return what.empty() ? "" : " " + what; }

}  // namespace

std::string ReadWholeFile(const std::string& path, const std::string& what) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(path + ": cannot open" + Named(what) + " (" + std::strerror(errno) + ")");
  std::string bytes;
  try {  // libstdc++ throws from the iterator, e.g. when `path` is a directory
    bytes.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  } catch (const std::ios_base::failure&) {
    throw Error(path + ": cannot read" + Named(what) + " (" + std::strerror(errno) + ")");
  }
  if (file.bad()) throw Error(path + ": cannot read" + Named(what));
  return bytes;
}

namespace {

// The process's umask, read from /proc (umask() itself cannot read it without changing it, a race
// with other threads); 022 where /proc does not say.
mode_t CurrentUmask() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Umask:", 0) == 0) return static_cast<mode_t>(std::strtoul(line.c_str() + 6, nullptr, 8));
  }
  return 022;
}

// Writes `file` to a new temporary beside it, flushed to disk; returns the temporary's path.
std::string WriteTemporary(const FileToWrite& file) {
  std::string temp = file.path + ".tmp-XXXXXX";
  const int fd = mkstemp(temp.data());
  if (fd < 0) throw Error(file.path + ": cannot create a file beside it (" + std::strerror(errno) + ")");
  // mkstemp creates the file 0600; give it the mode an ordinary create would.
  (void)::fchmod(fd, 0666 & ~CurrentUmask());
  std::size_t written = 0;
  while (written < file.bytes.size()) {
    const ssize_t n = ::write(fd, file.bytes.data() + written, file.bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    written += static_cast<std::size_t>(n);
  }
  const bool ok = written == file.bytes.size() && ::fsync(fd) == 0;
  const int saved_errno = errno;
  ::close(fd);
  if (!ok) {
    std::remove(temp.c_str());
    throw Error(file.path + ": cannot write" + Named(file.what) + " (" + std::strerror(saved_errno) + ")");
  }
  return temp;
}

}  // namespace

void WriteFilesAtomically(const std::vector<FileToWrite>& files) {
  std::vector<std::string> temps;
  try {
    for (const FileToWrite& file : files) temps.push_back(WriteTemporary(file));
  } catch (const Error&) {
    for (const std::string& temp : temps) std::remove(temp.c_str());
    throw;
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (std::rename(temps[i].c_str(), files[i].path.c_str()) != 0) {
      const int error = errno;
      for (std::size_t j = i; j < files.size(); ++j) std::remove(temps[j].c_str());
      throw Error(files[i].path + ": cannot write" + Named(files[i].what) + " (" +
                  std::strerror(error) + ")");
    }
  }
}

void WriteFileAtomically(const std::string& path, const std::string& bytes, const std::string& what) {
  WriteFilesAtomically({{path, bytes, what}});
}

}  // namespace cfid::internal
