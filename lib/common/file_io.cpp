#include "common/file_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cfid/common/error.hpp"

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

// The temporaries of a write to `path` are named `path.tmp-PID-XXXXXX`: PID is the writing
// process's, XXXXXX mkstemp's. A killed write leaves its temporary behind; the name tells a later
// write to the same path whose it was.
std::string TemporaryPrefix(const std::string& path) { return path + ".tmp-"; }

// A complete temporary, still open and locked (flock) by this process until it is renamed: the
// lock, not only the pid in its name, tells a later write that its writer is gone, which stays
// true across PID namespaces and after the pid has been reused.
struct Temporary {
  std::string path;
  int fd;
};

// Writes `file` to a new temporary beside it, flushed to disk.
Temporary WriteTemporary(const FileToWrite& file) {
  std::string temp = TemporaryPrefix(file.path) + std::to_string(::getpid()) + "-XXXXXX";
  const int fd = mkstemp(temp.data());
  if (fd < 0) throw Error(file.path + ": cannot create a file beside it (" + std::strerror(errno) + ")");
  // Between mkstemp and flock, the live pid in the name keeps RemoveStaleTemporaries away.
  (void)::flock(fd, LOCK_EX);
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
  if (!ok) {
    ::close(fd);
    std::remove(temp.c_str());
    throw Error(file.path + ": cannot write" + Named(file.what) + " (" + std::strerror(saved_errno) + ")");
  }
  return Temporary{temp, fd};
}

void Discard(const Temporary& temp) {
  std::remove(temp.path.c_str());
  ::close(temp.fd);
}

std::string FolderOf(const std::string& path) {
  const std::string folder = std::filesystem::path(path).parent_path().string();
  return folder.empty() ? "." : folder;
}

// Flushes the folder's entry list to disk, so that a rename into it survives a power loss.
// A file system that cannot sync a folder (EINVAL) keeps its own promises; other failures are
// reported, the file being in place but not known to be durable.
void SyncFolder(const std::string& folder, const std::string& path) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  const bool ok = fd >= 0 && (::fsync(fd) == 0 || errno == EINVAL);
  const int saved_errno = errno;
  if (fd >= 0) ::close(fd);
  if (!ok) {
    throw Error(path + ": written, but its folder cannot be flushed to disk (" + std::strerror(saved_errno) + ")");
  }
}

// Whether the process `pid` may still exist (EPERM: it exists, under another user).
bool ProcessMayExist(long pid) {
  return pid > 0 && pid <= std::numeric_limits<pid_t>::max() &&
         (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH);
}

// Removes the temporaries beside `path` of writes killed before their rename (see file_io.hpp).
void RemoveStaleTemporaries(const std::string& path) {
  const std::string folder = FolderOf(path);
  const std::string prefix = std::filesystem::path(TemporaryPrefix(path)).filename().string();
  // A folder that cannot be listed is left as it is: the write itself reports one it cannot use.
  std::error_code error;
  for (std::filesystem::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const std::filesystem::directory_entry& entry = *it;
    const std::string name = entry.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // PID-XXXXXX exactly: digits, '-', mkstemp's six characters.
    const std::string rest = name.substr(prefix.size());
    const std::size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || dash > 10 || rest.size() != dash + 7 ||
        rest.find_first_not_of("0123456789") != dash) {
      continue;
    }
    if (ProcessMayExist(std::stol(rest.substr(0, dash)))) continue;
    const int fd = ::open(entry.path().c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) continue;
    struct stat info {};
    // Unlocked: its writer is gone (a live writer holds the lock until its rename).
    if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode) && ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      ::unlink(entry.path().c_str());
    }
    ::close(fd);
  }
}

}  // namespace

void WriteFilesAtomically(const std::vector<FileToWrite>& files) {
  for (const FileToWrite& file : files) RemoveStaleTemporaries(file.path);
  std::vector<Temporary> temps;
  try {
    for (const FileToWrite& file : files) temps.push_back(WriteTemporary(file));
  } catch (const Error&) {
    for (const Temporary& temp : temps) Discard(temp);
    throw;
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (std::rename(temps[i].path.c_str(), files[i].path.c_str()) != 0) {
      const int error = errno;
      for (std::size_t j = i; j < files.size(); ++j) Discard(temps[j]);
      for (std::size_t j = 0; j < i; ++j) ::close(temps[j].fd);
      throw Error(files[i].path + ": cannot write" + Named(files[i].what) + " (" +
                  std::strerror(error) + ")");
    }
  }
  for (const Temporary& temp : temps) ::close(temp.fd);
  std::vector<std::string> folders;
  for (const FileToWrite& file : files) {
    const std::string folder = FolderOf(file.path);
    if (std::find(folders.begin(), folders.end(), folder) != folders.end()) continue;
    folders.push_back(folder);
    SyncFolder(folder, file.path);
  }
}

void CheckWritableBeside(const std::string& path) {
  Discard(WriteTemporary(FileToWrite{path, {}, {}}));
  // The rename would fail on a folder (EISDIR) only once everything else is done.
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw Error(path + ": cannot write (" + std::strerror(EISDIR) + ")");
}

void WriteFileAtomically(const std::string& path, const std::string& bytes, const std::string& what) {
  WriteFilesAtomically({{path, bytes, what}});
}

}  // namespace cfid::internal
