// File utilities. Atomic file replacement: write a temporary file in the same folder, flush
// it to disk (fsync), then rename it over the target. Readers see the old file or the new
// one, never a half-written one.
//
// THE TEMPORARY is PATH.tmp.<pid>.<16 random hex digits>, created with
// O_CREAT | O_EXCL | O_NOFOLLOW (a file or link planted at that name makes the open fail, it
// is never followed or overwritten). Temporaries of PATH left by a process that no longer
// exists (killed during a write) are removed by the next write of PATH.
//
// WITH keep_backup (calibrations: one generation kept as PATH.bak) the whole sequence runs
// under an exclusive flock on PATH.lock, so a second writer of the same PATH waits for the
// first and backs up the first's result:
//   1. lock PATH.lock, remove stale temporaries;
//   2. write and fsync the temporary;
//   3. hard-link PATH to PATH.bak.tmp.<pid>.<random>, then rename that over PATH.bak;
//   4. rename the temporary over PATH, fsync the directory, unlock.
// At every instant PATH holds the previous good file until step 4 replaces it, and after step
// 4 PATH.bak does; a kill at any point loses neither (step 3's rename swaps PATH.bak in one
// step, never leaving it missing).
#pragma once

#include <string>
#include <vector>

namespace astrodeck::io {

struct AtomicWriteOptions {
  // Keep the previous file as PATH.bak (calibrations keep one generation), under PATH.lock.
  bool keep_backup = false;
  // Test seam: called after steps 1-4 above with the step number (a test stands in for kill -9
  // by _exit() there, or holds the lock). Null in production.
  void (*after_step)(int step) = nullptr;
};

// Returns false with a message naming the file in *error; an existing `path` is untouched.
bool WriteFileAtomic(const std::string& path, const std::string& contents, std::string* error,
                     const AtomicWriteOptions& options = {});

// Before a long run: can `path` be written, and is it none of `inputs` (the same file by
// device and inode, also through links)? False with a message naming the path and why.
bool CheckOutputPath(const std::string& path, const std::vector<std::string>& inputs, std::string* error);

// Creates a directory and its parents; false with a message on failure.
bool MakeDirectories(const std::string& dir, std::string* error);

}  // namespace astrodeck::io
