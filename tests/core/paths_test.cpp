#include "fhc/core/paths.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "fhc/core/status.h"

namespace fhc {
namespace {
namespace fs = std::filesystem;

TEST(Paths, FindsTheSourceTreeFromTheBuildTree) {
  const fs::path root = DataRoot();
  EXPECT_TRUE(fs::is_directory(root / "configs"));
  EXPECT_TRUE(fs::is_directory(root / "data"));
}

TEST(Paths, EnvironmentOverrideWins) {
  const fs::path tmp = fs::temp_directory_path() / "fhc_paths_test_root";
  fs::create_directories(tmp / "configs" / "exercises");
  fs::create_directories(tmp / "data");
  std::ofstream(tmp / "configs" / "exercises" / "demo.yaml") << "name: demo\n";
  setenv("FHC_DATA_DIR", tmp.c_str(), 1);
  EXPECT_EQ(DataRoot(), tmp);
  EXPECT_EQ(ResolveShipped("demo", "configs/exercises", ".yaml"),
            tmp / "configs" / "exercises" / "demo.yaml");
  try {
    ResolveShipped("nope", "configs/exercises", ".yaml");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos);
  }
  unsetenv("FHC_DATA_DIR");
  fs::remove_all(tmp);
}

TEST(Paths, ExistingFileIsTakenAsIs) {
  const fs::path file = fs::temp_directory_path() / "fhc_paths_test.yaml";
  std::ofstream(file) << "x: 1\n";
  EXPECT_EQ(ResolveShipped(file.string(), "configs"), file);
  fs::remove(file);
  EXPECT_THROW(ResolveShipped("/no/such/dir/file.yaml", "configs"), Error);
}

}  // namespace
}  // namespace fhc
