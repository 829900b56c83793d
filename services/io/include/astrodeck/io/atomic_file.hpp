// File utilities. Atomic file replacement: write a temporary file in the same folder, flush
// it to disk (fsync), then rename it over the target. Readers see the old file or the new
// one, never a half-written one.
#pragma once

#include <string>

namespace astrodeck::io {

struct AtomicWriteOptions {
  // Keep the previous file as PATH.bak (calibrations keep one generation).
  bool keep_backup = false;
};

// Returns false with a message naming the file in *error; an existing `path` is untouched.
bool WriteFileAtomic(const std::string& path, const std::string& contents, std::string* error,
                     const AtomicWriteOptions& options = {});

// Creates a directory and its parents; false with a message on failure.
bool MakeDirectories(const std::string& dir, std::string* error);

}  // namespace astrodeck::io
