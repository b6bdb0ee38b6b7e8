#pragma once
// Whole-file reads and atomic writes, with errors that name the file. Private to lib/.

#include <string>
#include <vector>

namespace cfid::internal {

/// The bytes of the file at `path`.
/// @param what how messages call the file ("library file"), or empty
/// @throws cfid::Error naming `path` if it cannot be opened or read (a directory, say).
[[nodiscard]] std::string ReadWholeFile(const std::string& path, const std::string& what);

/// Writes `bytes` to a temporary file beside `path` (`path.tmp-PID-XXXXXX`), flushes it to disk,
/// renames it over `path` and flushes the folder, so that readers see either the old file or the
/// whole new one, and the new one survives a crash of the machine once this returns. First removes
/// the temporaries that writes to `path` killed before their rename left: those whose process PID
/// no longer exists and that no process holds locked (a live write, even one in another PID
/// namespace, holds its temporary locked until its rename).
/// @throws cfid::Error naming `path` if any step fails; the temporary file is removed then.
void WriteFileAtomically(const std::string& path, const std::string& bytes, const std::string& what);

/// Whether WriteFileAtomically could write `path` now: creates a temporary beside it, as the
/// write would, and removes it. For a long job (a compile of hours) to refuse an output it
/// cannot write before it starts rather than when it is done.
/// @throws cfid::Error naming `path`, with the message the write would give, if it cannot.
void CheckWritableBeside(const std::string& path);

/// A file for WriteFilesAtomically.
struct FileToWrite {
  std::string path;
  std::string bytes;
  std::string what;
};

/// Writes every file to a temporary beside it and flushes it; only when all are complete are they
/// renamed over their paths, in order, and their folders flushed. On failure the temporaries are
/// removed and no path changed. Killed writes' temporaries are removed first, as
/// WriteFileAtomically does.
void WriteFilesAtomically(const std::vector<FileToWrite>& files);

}  // namespace cfid::internal
