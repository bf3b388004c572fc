#include "lib/common/file_io.h"

#include <dirent.h>
#include <fcntl.h>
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

TEST_F(FileIoTest, IdentityIsTheFileNotItsName) {
  const std::string path = dir_ + "/p.csv";
  ASSERT_TRUE(WriteFileAtomically(path, "data").ok());
  ASSERT_EQ(::link(path.c_str(), (dir_ + "/hard").c_str()), 0);
  ASSERT_EQ(::symlink(path.c_str(), (dir_ + "/soft").c_str()), 0);
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/copy", "data").ok());
  const auto id = IdentifyFile(path);
  ASSERT_TRUE(id.has_value());
  EXPECT_TRUE(id->regular);
  EXPECT_EQ(*IdentifyFile(dir_ + "/./p.csv"), *id);
  EXPECT_EQ(*IdentifyFile(dir_ + "/hard"), *id);
  EXPECT_EQ(*IdentifyFile(dir_ + "/soft"), *id);
  EXPECT_FALSE(*IdentifyFile(dir_ + "/copy") == *id);
  EXPECT_FALSE(IdentifyFile(dir_ + "/none").has_value());
  EXPECT_TRUE(IdentifyFile(dir_)->directory);
  ASSERT_EQ(::symlink((dir_ + "/none").c_str(), (dir_ + "/dangling").c_str()), 0);
  EXPECT_FALSE(IdentifyFile(dir_ + "/dangling").has_value());
  EXPECT_TRUE(NameExists(dir_ + "/dangling"));  // a name is taken all the same
  EXPECT_FALSE(NameExists(dir_ + "/none"));
}

TEST_F(FileIoTest, RefuseKeepsAnExistingFileAndReplaceRenames) {
  const std::string path = dir_ + "/out.csv";
  ASSERT_TRUE(WriteOutputFile(path, "old", ExistingOutput::kRefuse).ok());
  struct stat before{};
  ASSERT_EQ(::stat(path.c_str(), &before), 0);
  const Status refused = WriteOutputFile(path, "new", ExistingOutput::kRefuse);
  EXPECT_EQ(refused.code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(refused.message(), path + ": exists; pass --force to replace it");
  EXPECT_EQ(*ReadFileToString(path), "old");
  // A reader of the old file keeps it whole while the new one replaces it.
  const int reader = ::open(path.c_str(), O_RDONLY);
  ASSERT_GE(reader, 0);
  ASSERT_TRUE(WriteOutputFile(path, "new", ExistingOutput::kReplace).ok());
  char buffer[8] = {};
  EXPECT_EQ(::read(reader, buffer, sizeof buffer), 3);
  EXPECT_EQ(std::string(buffer), "old");
  ::close(reader);
  EXPECT_EQ(*ReadFileToString(path), "new");
  struct stat after{};
  ASSERT_EQ(::stat(path.c_str(), &after), 0);
  EXPECT_NE(after.st_ino, before.st_ino);
  EXPECT_EQ(Entries(), std::vector<std::string>{"out.csv"});
}

TEST_F(FileIoTest, AFileThatAppearedMeanwhileIsNeverReplaced) {
  // The check before the work found the name free; while the command ran,
  // someone wrote a file there. The final write must not replace it.
  const std::string path = dir_ + "/points.csv";
  Result<PendingFile> pending = PendingFile::Create(path);
  ASSERT_TRUE(pending.ok());
  ASSERT_TRUE(pending->Write("the command's result").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "someone else's data").ok());
  const Status s = pending->Commit(ExistingOutput::kRefuse);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(*ReadFileToString(path), "someone else's data");
  EXPECT_EQ(Entries(), std::vector<std::string>{"points.csv"});  // no temporary left
}

TEST_F(FileIoTest, PublishNamesAFileStillBeingWritten) {
  const std::string path = dir_ + "/run.log";
  Result<PendingFile> pending = PendingFile::Create(path);
  ASSERT_TRUE(pending.ok());
  ASSERT_TRUE(pending->Write("head").ok());
  EXPECT_FALSE(NameExists(path));
  ASSERT_TRUE(pending->Publish(ExistingOutput::kRefuse).ok());
  ASSERT_TRUE(pending->Write("+tail").ok());
  ASSERT_TRUE(pending->Commit(ExistingOutput::kRefuse).ok());
  EXPECT_EQ(*ReadFileToString(path), "head+tail");
  EXPECT_EQ(Entries(), std::vector<std::string>{"run.log"});
}

TEST_F(FileIoTest, ADiscardedOrDestroyedPendingFileLeavesNothing) {
  {
    Result<PendingFile> pending = PendingFile::Create(dir_ + "/a");
    ASSERT_TRUE(pending.ok());
    ASSERT_TRUE(pending->Write("x").ok());
    EXPECT_EQ(Entries().size(), 1u);  // the temporary file
  }
  EXPECT_TRUE(Entries().empty());
  Result<PendingFile> pending = PendingFile::Create(dir_ + "/b");
  ASSERT_TRUE(pending.ok());
  pending->Discard();
  EXPECT_TRUE(Entries().empty());
}

TEST_F(FileIoTest, ASymlinkedOutputReplacesItsTargetAndStaysALink) {
  const std::string target = dir_ + "/target.json";
  ASSERT_TRUE(WriteFileAtomically(target, "old").ok());
  ASSERT_EQ(::symlink(target.c_str(), (dir_ + "/link.json").c_str()), 0);
  ASSERT_TRUE(WriteOutputFile(dir_ + "/link.json", "new", ExistingOutput::kReplace).ok());
  struct stat info{};
  ASSERT_EQ(::lstat((dir_ + "/link.json").c_str(), &info), 0);
  EXPECT_TRUE(S_ISLNK(info.st_mode));
  EXPECT_EQ(*ReadFileToString(target), "new");
}

TEST_F(FileIoTest, AFifoIsWrittenInPlace) {
  // A stream (a FIFO here, /dev/stdout in use) has nothing to replace. The
  // test's own FIFO, never a device of the machine: a regression would
  // rename a file over it.
  const std::string fifo = dir_ + "/stream";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  EXPECT_TRUE(WriteOutputFile(fifo, "one", ExistingOutput::kReplace).ok());
  EXPECT_TRUE(WriteOutputFile(fifo, "two", ExistingOutput::kRefuse).ok());
  char buffer[16] = {};
  EXPECT_EQ(::read(reader, buffer, sizeof buffer), 6);
  EXPECT_EQ(std::string(buffer), "onetwo");
  ::close(reader);
  struct stat info{};
  ASSERT_EQ(::lstat(fifo.c_str(), &info), 0);
  EXPECT_TRUE(S_ISFIFO(info.st_mode));
  EXPECT_EQ(Entries(), std::vector<std::string>{"stream"});
  EXPECT_EQ(WriteOutputFile(dir_, "x", ExistingOutput::kReplace).code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace samara
