// Atomic writes (atomic_file.hpp): no planted link is followed, stale temporaries are cleaned,
// a kill at any step leaves the previous good file on disk, and two writers of one file are
// serialised by its lock. Processes stand in for kill -9 and for a concurrent writer; they
// are synchronised by pipes (events), never by sleeps.
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "astrodeck/io/atomic_file.hpp"

namespace astrodeck::io {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "astrodeck_atomic_" + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void Write(const std::string& path, const std::string& text, bool keep_backup = true) {
  std::string error;
  AtomicWriteOptions options;
  options.keep_backup = keep_backup;
  ASSERT_TRUE(WriteFileAtomic(path, text, &error, options)) << error;
}

// Temporaries beside `path` (anything named PATH.tmp.* or PATH.bak.tmp.*).
int Temporaries(const std::string& path) {
  const std::string base = fs::path(path).filename().string();
  int n = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(path).parent_path())) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(base + ".tmp.", 0) == 0 || name.rfind(base + ".bak.tmp.", 0) == 0) ++n;
  }
  return n;
}

pid_t DeadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

TEST(AtomicFile, ALinkPlantedAtATemporaryNameIsNeverFollowed) {
  const std::string dir = TempDir("symlink");
  const std::string victim = dir + "/victim.txt";
  std::ofstream(victim) << "precious";
  const std::string path = dir + "/cal.yaml";
  // The old, predictable name (PATH.tmp.PID) and the backup's, as an attacker would plant them.
  const std::string pid = std::to_string(::getpid());
  fs::create_symlink(victim, path + ".tmp." + pid);
  fs::create_symlink(victim, path + ".bak");
  Write(path, "v1");
  Write(path, "v2");
  EXPECT_EQ(ReadText(victim), "precious");
  EXPECT_EQ(ReadText(path), "v2");
  EXPECT_EQ(ReadText(path + ".bak"), "v1");  // the planted link was replaced, not written through
  EXPECT_FALSE(fs::is_symlink(path + ".bak"));
}

TEST(AtomicFile, TemporariesOfDeadProcessesAreRemovedAndLiveOnesKept) {
  const std::string dir = TempDir("stale");
  const std::string path = dir + "/cal.yaml";
  const std::string dead = std::to_string(DeadPid());
  const std::string alive = std::to_string(::getpid());
  for (const std::string& name : {path + ".tmp." + dead + ".0123456789abcdef", path + ".bak.tmp." + dead + ".0f",
                                  path + ".tmp." + alive + ".fedcba9876543210", dir + "/other.yaml.tmp." + dead + ".1"}) {
    std::ofstream(name) << "left behind";
  }
  Write(path, "v1", /*keep_backup=*/false);
  EXPECT_FALSE(fs::exists(path + ".tmp." + dead + ".0123456789abcdef"));
  EXPECT_FALSE(fs::exists(path + ".bak.tmp." + dead + ".0f"));
  EXPECT_TRUE(fs::exists(path + ".tmp." + alive + ".fedcba9876543210"));  // a writer that may still be running
  EXPECT_TRUE(fs::exists(dir + "/other.yaml.tmp." + dead + ".1"));          // another file's
  EXPECT_EQ(ReadText(path), "v1");
}

int g_crash_at_step = 0;
void CrashAt(int step) {
  if (step == g_crash_at_step) ::_exit(9);  // kill -9: no cleanup, no flush
}

TEST(AtomicFile, AKillAtAnyStepKeepsThePreviousGoodFileOnDisk) {
  for (int step = 1; step <= 4; ++step) {
    SCOPED_TRACE("killed after step " + std::to_string(step));
    const std::string path = TempDir("kill" + std::to_string(step)) + "/cal.yaml";
    Write(path, "v1");
    Write(path, "v2");  // the previous good file is v2, its backup v1
    g_crash_at_step = step;
    const pid_t child = ::fork();
    if (child == 0) {
      AtomicWriteOptions options;
      options.keep_backup = true;
      options.after_step = CrashAt;
      std::string error;
      WriteFileAtomic(path, "v3", &error, options);
      ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 9);
    const std::string now = ReadText(path), backup = ReadText(path + ".bak");
    EXPECT_EQ(now, step < 4 ? "v2" : "v3");
    EXPECT_EQ(backup, step < 3 ? "v1" : "v2");
    EXPECT_TRUE(now == "v2" || backup == "v2");  // the previous good file is always there
    // The next write cleans what the killed one left and keeps v3 or v2 as the backup.
    Write(path, "v4");
    EXPECT_EQ(ReadText(path), "v4");
    EXPECT_EQ(ReadText(path + ".bak"), now);
    EXPECT_EQ(Temporaries(path), 0);
  }
}

int g_locked_pipe = -1;   // the writer reports "I hold the lock" on it
int g_release_pipe = -1;  // and waits on this one before it goes on
void HoldTheLock(int step) {
  if (step != 1) return;
  const char byte = 'L';
  if (::write(g_locked_pipe, &byte, 1) != 1) ::_exit(3);
  char go = 0;
  if (::read(g_release_pipe, &go, 1) != 1) ::_exit(4);
}

TEST(AtomicFile, ASecondWriterWaitsForTheLockAndBacksUpTheFirstOnesFile) {
  const std::string path = TempDir("lock") + "/cal.yaml";
  Write(path, "original");
  int locked[2], release[2];
  ASSERT_EQ(::pipe(locked), 0);
  ASSERT_EQ(::pipe(release), 0);
  const pid_t first = ::fork();
  if (first == 0) {
    g_locked_pipe = locked[1];
    g_release_pipe = release[0];
    AtomicWriteOptions options;
    options.keep_backup = true;
    options.after_step = HoldTheLock;
    std::string error;
    ::_exit(WriteFileAtomic(path, "first", &error, options) ? 0 : 1);
  }
  char byte = 0;
  ASSERT_EQ(::read(locked[0], &byte, 1), 1);  // the first writer holds the lock now
  const int probe = ::open((path + ".lock").c_str(), O_RDWR);
  ASSERT_GE(probe, 0);
  EXPECT_NE(::flock(probe, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(errno, EWOULDBLOCK);
  ::close(probe);
  const pid_t second = ::fork();
  if (second == 0) {
    std::string error;
    AtomicWriteOptions options;
    options.keep_backup = true;
    ::_exit(WriteFileAtomic(path, "second", &error, options) ? 0 : 1);
  }
  ASSERT_EQ(::write(release[1], "g", 1), 1);
  int status = 0;
  ASSERT_EQ(::waitpid(first, &status, 0), first);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ASSERT_EQ(::waitpid(second, &status, 0), second);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // Serialised: the second backed up the first's result, which is not lost.
  EXPECT_EQ(ReadText(path), "second");
  EXPECT_EQ(ReadText(path + ".bak"), "first");
  for (int fd : {locked[0], locked[1], release[0], release[1]}) ::close(fd);
}

TEST(AtomicFile, AnOutputThatIsAnInputOrInAMissingFolderIsRefused) {
  const std::string dir = TempDir("check");
  std::ofstream(dir + "/frames.csv") << "file,utc,exposure_s\n";
  fs::create_hard_link(dir + "/frames.csv", dir + "/hard.csv");
  std::string error;
  EXPECT_TRUE(CheckOutputPath(dir + "/cal.yaml", {dir + "/frames.csv"}, &error)) << error;
  EXPECT_FALSE(CheckOutputPath(dir + "/hard.csv", {dir + "/frames.csv"}, &error));
  EXPECT_EQ(error, dir + "/hard.csv: is also an input (" + dir +
                       "/frames.csv); writing it would destroy that input: choose another file");
  EXPECT_FALSE(CheckOutputPath(dir + "/missing/cal.yaml", {}, &error));
  EXPECT_EQ(error, dir + "/missing/cal.yaml: cannot write: the folder " + dir + "/missing does not exist");
  EXPECT_FALSE(CheckOutputPath(dir, {}, &error));  // the folder itself
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;
}

}  // namespace
}  // namespace astrodeck::io
