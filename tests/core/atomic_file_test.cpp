// WriteFileAtomically and DirectoryLock: what a symlink planted at an output name does
// (nothing to its victim), what a failure leaves (nothing partial), one lock per directory.
#include "fhc/core/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fhc/core/dir_lock.h"
#include "fhc/core/status.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path FreshDir(const std::string& name) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("fhc_atomic_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(WriteFileAtomically, WritesAndReplacesAWholeFile) {
  const fs::path dir = FreshDir("plain");
  fhc::WriteFileAtomically(dir / "out.yaml", "first\n");
  fhc::WriteFileAtomically(dir / "out.yaml", "second\n");
  EXPECT_EQ(Slurp(dir / "out.yaml"), "second\n");
  EXPECT_FALSE(fs::exists(dir / "out.yaml.tmp"));
  fs::remove_all(dir);
}

TEST(WriteFileAtomically, ASymlinkPlantedAtTheTemporaryNameIsNotFollowed) {
  const fs::path dir = FreshDir("tmp_link");
  const fs::path victim = dir / "victim.txt";
  std::ofstream(victim) << "precious";
  fs::create_symlink(victim, dir / "summary.csv.tmp");
  fhc::WriteFileAtomically(dir / "summary.csv", "a,b\n1,2\n");
  EXPECT_EQ(Slurp(victim), "precious");
  EXPECT_EQ(Slurp(dir / "summary.csv"), "a,b\n1,2\n");
  EXPECT_FALSE(fs::is_symlink(dir / "summary.csv"));
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "summary.csv.tmp")));
  fs::remove_all(dir);
}

TEST(WriteFileAtomically, ASymlinkPlantedAtTheFinalNameIsReplacedNotWrittenThrough) {
  const fs::path dir = FreshDir("final_link");
  const fs::path victim = dir / "victim.txt";
  std::ofstream(victim) << "precious";
  fs::create_symlink(victim, dir / "plant.yaml");
  fhc::WriteFileAtomically(dir / "plant.yaml", "robots: {}\n", fhc::ExitCode::kCantCreate);
  EXPECT_EQ(Slurp(victim), "precious");
  EXPECT_FALSE(fs::is_symlink(dir / "plant.yaml"));
  EXPECT_EQ(Slurp(dir / "plant.yaml"), "robots: {}\n");
  fs::remove_all(dir);
}

// A write that fails (here: past a file-size limit, in a child process) leaves neither a
// partial file under the final name nor the temporary, and says why with the given code.
TEST(WriteFileAtomically, AFailedWriteLeavesNothingPartial) {
  const fs::path dir = FreshDir("efbig");
  std::ofstream(dir / "out.csv") << "old\n";
  const pid_t pid = fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{1000, 1000};
    setrlimit(RLIMIT_FSIZE, &limit);
    try {
      fhc::WriteFileAtomically(dir / "out.csv", std::string(5000, 'x'), fhc::ExitCode::kIoError);
    } catch (const fhc::Error& e) {
      const bool named = std::string(e.what()).find("out.csv.tmp: cannot write: File too large") !=
                         std::string::npos;
      _exit(e.code() == fhc::ExitCode::kIoError && named ? 0 : 2);
    }
    _exit(1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: no error, 2: wrong code or message";
  EXPECT_EQ(Slurp(dir / "out.csv"), "old\n");
  EXPECT_FALSE(fs::exists(dir / "out.csv.tmp"));
  fs::remove_all(dir);
}

TEST(DirectoryLock, OneHolderAtATime) {
  const fs::path dir = FreshDir("lock");
  {
    const fhc::DirectoryLock first(dir);
    try {
      const fhc::DirectoryLock second(dir);
      ADD_FAILURE() << "a second lock on a held directory was granted";
    } catch (const fhc::Error& e) {
      EXPECT_EQ(e.code(), fhc::ExitCode::kCantCreate);
      EXPECT_THAT(e.what(), HasSubstr("another fhc run is writing into this directory"));
    }
  }
  EXPECT_NO_THROW(fhc::DirectoryLock again(dir));  // released with its holder
  fs::remove_all(dir);
}

}  // namespace
