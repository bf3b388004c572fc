// The shipped example datasets are exactly what make_datasets writes, so
// they can never go stale: regenerate into a temp dir and compare bytes.
#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "test/apps/sysid/cli_runner.h"

namespace samara::testing {
namespace {

namespace fs = std::filesystem;

std::set<std::string> FilesUnder(const fs::path& root) {
  std::set<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) files.insert(fs::relative(entry.path(), root).string());
  }
  return files;
}

TEST(DatasetsFreshTest, ShippedFilesAreTheGeneratorsOutput) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  const std::string command = std::string(MAKE_DATASETS_PATH) + " " + dir.path();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const fs::path fresh = fs::path(dir.path()) / "sysid";
  const fs::path shipped = fs::path(SAMARA_DATASETS_DIR) / "sysid";
  const std::set<std::string> made = FilesUnder(fresh);
  ASSERT_GE(made.size(), 10u);
  EXPECT_EQ(made, FilesUnder(shipped))
      << "datasets/sysid/ differs from what make_datasets writes; regenerate with "
         "`make_datasets datasets` from the source root";
  for (const std::string& name : made) {
    EXPECT_EQ(ReadWholeFile((fresh / name).string()), ReadWholeFile((shipped / name).string()))
        << name << " is stale: regenerate with `make_datasets datasets`";
  }
}

}  // namespace
}  // namespace samara::testing
