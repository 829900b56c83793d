#include "astrodeck/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <sys/stat.h>

namespace astrodeck::io {
namespace {

std::string DirectoryOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

bool WriteFileAtomic(const std::string& path, const std::string& contents, std::string* error,
                     const AtomicWriteOptions& options) {
  const std::string temp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  auto fail = [&](const std::string& what, const std::string& file) {
    if (error != nullptr) *error = file + ": " + what + ": " + std::strerror(errno);
    std::remove(temp.c_str());
    return false;
  };
  std::FILE* file = std::fopen(temp.c_str(), "wb");
  if (file == nullptr) return fail("cannot create", temp);
  const bool written = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size() &&
                       std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
  if (std::fclose(file) != 0 || !written) return fail("cannot write", temp);
  if (options.keep_backup && ::access(path.c_str(), F_OK) == 0) {
    // A hard link keeps the old contents as .bak without a window where `path` is missing.
    const std::string backup = path + ".bak";
    std::remove(backup.c_str());
    if (::link(path.c_str(), backup.c_str()) != 0) return fail("cannot keep backup", backup);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) return fail("cannot rename to " + path, temp);
  // The rename is durable only once the directory entry is on disk.
  const int dir = ::open(DirectoryOf(path).c_str(), O_RDONLY | O_DIRECTORY);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return true;
}

bool MakeDirectories(const std::string& dir, std::string* error) {
  std::string partial;
  std::stringstream parts(dir);
  if (!dir.empty() && dir[0] == '/') partial = "/";
  for (std::string part; std::getline(parts, part, '/');) {
    if (part.empty()) continue;
    partial += part + "/";
    if (::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
      if (error != nullptr) *error = partial + ": cannot create directory: " + std::strerror(errno);
      return false;
    }
  }
  return true;
}

}  // namespace astrodeck::io
