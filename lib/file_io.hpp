#pragma once
// Whole-file reads and atomic writes, with errors that name the file. Private to lib/.

#include <string>
#include <vector>

namespace cfid::internal {

/// The bytes of the file at `path`.
/// @param what how messages call the file ("library file"), or empty
/// @throws cfid::Error naming `path` if it cannot be opened or read (a directory, say).
[[nodiscard]] std::string ReadWholeFile(const std::string& path, const std::string& what);

/// Writes `bytes` to a temporary file beside `path`, flushes it to disk, and renames it over
/// `path`, so that readers see either the old file or the whole new one.
/// @throws cfid::Error naming `path` if any step fails; the temporary file is removed then.
void WriteFileAtomically(const std::string& path, const std::string& bytes, const std::string& what);

/// A file for WriteFilesAtomically.
struct FileToWrite {
  std::string path;
  std::string bytes;
  std::string what;
};

/// Writes every file to a temporary beside it and flushes it; only when all are complete are they
/// renamed over their paths, in order. On failure the temporaries are removed and no path changed.
void WriteFilesAtomically(const std::vector<FileToWrite>& files);

}  // namespace cfid::internal
