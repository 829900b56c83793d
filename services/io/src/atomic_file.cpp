#include "astrodeck/io/atomic_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>

namespace astrodeck::io {
namespace {

std::string DirectoryOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string BaseNameOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string Unpredictable() {
  std::random_device device;
  const unsigned long long value = (static_cast<unsigned long long>(device()) << 32) ^ device();
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", value);
  return text;
}

std::string SystemError(const std::string& file, const std::string& what) {
  return file + ": " + what + ": " + std::strerror(errno);
}

// PREFIX<pid>.<random> names a temporary of a process; it is stale when that process is gone.
bool IsStaleTemporary(const std::string& name, const std::string& prefix) {
  if (name.compare(0, prefix.size(), prefix) != 0) return false;
  const std::string rest = name.substr(prefix.size());
  char* end = nullptr;
  const long pid = std::strtol(rest.c_str(), &end, 10);
  if (end == rest.c_str() || *end != '.' || pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

void RemoveStaleTemporaries(const std::string& path) {
  const std::string base = BaseNameOf(path);
  const std::string dir = DirectoryOf(path);
  DIR* listing = ::opendir(dir.c_str());
  if (listing == nullptr) return;
  while (const dirent* entry = ::readdir(listing)) {
    const std::string name = entry->d_name;
    if (IsStaleTemporary(name, base + ".tmp.") || IsStaleTemporary(name, base + ".bak.tmp.")) {
      ::unlink((dir + "/" + name).c_str());  // a link is removed, never followed
    }
  }
  ::closedir(listing);
}

// Creates PATH.tmp.<pid>.<random> exclusively; -1 with *name the last name tried.
int CreateTemporary(const std::string& prefix, std::string* name) {
  for (int attempt = 0; attempt < 8; ++attempt) {
    *name = prefix + std::to_string(static_cast<long>(::getpid())) + "." + Unpredictable();
    const int fd = ::open(name->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  return -1;
}

bool WriteAll(int fd, const std::string& contents) {
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return ::fsync(fd) == 0;
}

// The exclusive lock of a backed-up write, released (and closed) on destruction.
class FileLock {
 public:
  bool Acquire(const std::string& lock_path, std::string* error) {
    fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      *error = SystemError(lock_path, "cannot open the lock file");
      return false;
    }
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      *error = SystemError(lock_path, "cannot lock");
      return false;
    }
    return true;
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the flock
  }

 private:
  int fd_ = -1;
};

}  // namespace

bool WriteFileAtomic(const std::string& path, const std::string& contents, std::string* error,
                     const AtomicWriteOptions& options) {
  std::string message;
  std::string temp;
  auto fail = [&](const std::string& text) {
    if (error != nullptr) *error = text;
    if (!temp.empty()) ::unlink(temp.c_str());
    return false;
  };
  auto step = [&](int number) {
    if (options.after_step != nullptr) options.after_step(number);
  };
  FileLock lock;
  if (options.keep_backup) {
    if (!lock.Acquire(path + ".lock", &message)) return fail(message);
    step(1);
  }
  RemoveStaleTemporaries(path);
  const int fd = CreateTemporary(path + ".tmp.", &temp);
  if (fd < 0) {
    const std::string text = SystemError(temp, "cannot create");
    temp.clear();  // not ours: never remove what we did not create
    return fail(text);
  }
  const bool written = WriteAll(fd, contents);
  if (::close(fd) != 0 || !written) return fail(SystemError(temp, "cannot write"));
  if (options.keep_backup) step(2);
  struct stat existing {};
  if (options.keep_backup && ::lstat(path.c_str(), &existing) == 0) {
    // A hard link keeps the old contents without a window where `path` is missing; it is
    // made under a temporary name and renamed over PATH.bak, so the previous backup is
    // replaced in one step.
    std::string backup_temp = path + ".bak.tmp." + std::to_string(static_cast<long>(::getpid())) + "." + Unpredictable();
    if (::link(path.c_str(), backup_temp.c_str()) != 0) return fail(SystemError(backup_temp, "cannot keep backup"));
    if (std::rename(backup_temp.c_str(), (path + ".bak").c_str()) != 0) {
      const std::string text = SystemError(path + ".bak", "cannot keep backup");
      ::unlink(backup_temp.c_str());
      return fail(text);
    }
    // When PATH.bak already was a link to PATH's file (a write killed after this step),
    // rename() leaves both names in place: the temporary link must go.
    ::unlink(backup_temp.c_str());
    step(3);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) return fail(SystemError(temp, "cannot rename to " + path));
  temp.clear();
  // The rename is durable only once the directory entry is on disk.
  const int dir = ::open(DirectoryOf(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  if (options.keep_backup) step(4);
  return true;
}

bool CheckOutputPath(const std::string& path, const std::vector<std::string>& inputs, std::string* error) {
  const std::string dir = DirectoryOf(path);
  struct stat info {};
  if (::stat(dir.c_str(), &info) != 0 || !S_ISDIR(info.st_mode)) {
    *error = path + ": cannot write: the folder " + dir + " does not exist";
    return false;
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    *error = SystemError(path, "cannot write into " + dir);
    return false;
  }
  if (::stat(path.c_str(), &info) == 0) {
    if (!S_ISREG(info.st_mode)) {
      *error = path + ": cannot write: exists and is not a regular file";
      return false;
    }
    for (const std::string& input : inputs) {
      struct stat other {};
      if (::stat(input.c_str(), &other) == 0 && other.st_dev == info.st_dev && other.st_ino == info.st_ino) {
        *error = path + ": is also an input (" + input + "); writing it would destroy that input: choose another file";
        return false;
      }
    }
    return true;
  }
  // Not there yet: it may still be named twice (two outputs given one file), by a path that
  // resolves to the same place.
  std::error_code ignored;
  const std::filesystem::path target = std::filesystem::weakly_canonical(path, ignored);
  for (const std::string& input : inputs) {
    if (!target.empty() && std::filesystem::weakly_canonical(input, ignored) == target) {
      *error = path + ": is also an input or output (" + input + "): choose another file";
      return false;
    }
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
