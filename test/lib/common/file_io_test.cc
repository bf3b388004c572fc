#include "lib/common/file_io.h"

#include <dirent.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

namespace samara {
namespace {

class FileIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/samara_file_io_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    for (const std::string& name : Entries()) ::unlink((dir_ + "/" + name).c_str());
    ::rmdir(dir_.c_str());
  }
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    DIR* dir = ::opendir(dir_.c_str());
    if (dir == nullptr) return names;
    while (dirent* entry = ::readdir(dir)) {
      const std::string name = entry->d_name;
      if (name != "." && name != "..") names.push_back(name);
    }
    ::closedir(dir);
    return names;
  }
  std::string dir_;
};

TEST_F(FileIoTest, WritesAtomicallyAndReadsBack) {
  const std::string path = dir_ + "/out.json";
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(path, std::string(100000, 'x')).ok());
  const auto text = ReadFileToString(path);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text, std::string(100000, 'x'));
  // No temporary file is left behind.
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.json"});
  struct stat info {};
  ASSERT_EQ(::stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0644u);
}

TEST_F(FileIoTest, AFailedWriteLeavesTheOldFile) {
  const std::string path = dir_ + "/out.json";
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  // Renaming onto a directory fails after the data was written.
  const std::string blocked = dir_ + "/sub";
  ASSERT_EQ(::mkdir(blocked.c_str(), 0755), 0);
  const Status status = WriteFileAtomically(blocked, "new");
  EXPECT_FALSE(status.ok());
  ::rmdir(blocked.c_str());
  EXPECT_EQ(*ReadFileToString(path), "old");
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.json"});
}

TEST_F(FileIoTest, ErrorsNameThePath) {
  const auto missing = ReadFileToString(dir_ + "/nope.csv");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(), dir_ + "/nope.csv: no such file");
  const auto directory = ReadFileToString(dir_);
  EXPECT_EQ(directory.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(directory.status().message().find(dir_), std::string::npos);
  const Status no_dir = WriteFileAtomically(dir_ + "/no/such/dir/out.json", "x");
  EXPECT_EQ(no_dir.code(), StatusCode::kNotFound);
  EXPECT_NE(no_dir.message().find("out.json"), std::string::npos);
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/big", std::string(2000, 'y')).ok());
  EXPECT_EQ(ReadFileToString(dir_ + "/big", 1000).status().code(), StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace samara
