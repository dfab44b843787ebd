// StagedOutputDir: one writer per folder, its own staging folder, nothing of the user's removed
// (issue 18, defects 2-4).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "experiments/output_dir.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::TempDir;
using testing::WriteAll;

const OutputKind kKind{"out.yaml", "# sdslam test", {"added.json"}};

Status WriteOutput(const std::string& dir, const std::string& payload) {
  StagedOutputDir s;
  SDSLAM_RETURN_IF_ERROR(s.Begin(dir, kKind));
  WriteAll(s.staging_dir() + "/out.yaml", "# sdslam test\n");
  WriteAll(s.staging_dir() + "/data.txt", payload);
  return s.Commit();
}

TEST(StagedOutputDir, WritesReplacesAndLeavesNothingBeside) {
  TempDir dir;
  const std::string out = dir / "out";
  ASSERT_TRUE(WriteOutput(out, "one").ok());
  EXPECT_EQ(ReadAll(out + "/data.txt"), "one");
  WriteAll(out + "/added.json", "{}");  // what another command adds later is ours too
  ASSERT_TRUE(WriteOutput(out, "two").ok());
  EXPECT_EQ(ReadAll(out + "/data.txt"), "two");
  EXPECT_FALSE(fs::exists(out + "/added.json"));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path()))
    names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"out"});  // no staging folder, no lock file left
}

TEST(StagedOutputDir, ASecondWriterFailsAtOnceWhileTheFirstHoldsTheFolder) {
  TempDir dir;
  const std::string out = dir / "out";
  StagedOutputDir first;
  ASSERT_TRUE(first.Begin(out, kKind).ok());
  // The lock is per process (flock): the second writer is a child process.
  const pid_t child = fork();
  if (child == 0) {
    StagedOutputDir second;
    const Status st = second.Begin(out, kKind);
    _exit(!st.ok() && st.message().find("another sdslam process is writing") != std::string::npos
              ? 0
              : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  WriteAll(first.staging_dir() + "/out.yaml", "# sdslam test\n");
  ASSERT_TRUE(first.Commit().ok());
  EXPECT_TRUE(WriteOutput(out, "after").ok());  // free again once the first committed
}

TEST(StagedOutputDir, NeverRemovesAUserFolderNamedLikeAStagingFolder) {
  TempDir dir;
  const std::string out = dir / "out";
  fs::create_directory(out + ".partial");
  WriteAll(out + ".partial/thesis.tex", "years of work");
  WriteAll(out + ".lock", "my notes about locks");
  ASSERT_TRUE(WriteOutput(out, "x").ok());
  EXPECT_EQ(ReadAll(out + ".partial/thesis.tex"), "years of work");
  EXPECT_EQ(ReadAll(out + ".lock"), "my notes about locks");  // locked, read, never removed
  {
    StagedOutputDir s;
    ASSERT_TRUE(s.Begin(out, kKind).ok());
    EXPECT_NE(s.staging_dir(), out + ".partial");
    EXPECT_NE(s.staging_dir().find(".partial-" + std::to_string(getpid()) + "-"),
              std::string::npos);
    s.Abort();
    EXPECT_FALSE(fs::exists(s.staging_dir()));
  }
  EXPECT_TRUE(fs::exists(out + ".partial/thesis.tex"));
}

TEST(StagedOutputDir, RefusesFoldersHoldingWhatSdslamDidNotWrite) {
  TempDir dir;
  const std::string out = dir / "out";
  fs::create_directory(out);
  WriteAll(out + "/notes.txt", "mine");
  Status st = WriteOutput(out, "x");
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("was not written by sdslam"), std::string::npos) << st.message();
  // An output of ours with a user's file or folder put into it is refused too, and kept.
  const std::string out2 = dir / "out2";
  ASSERT_TRUE(WriteOutput(out2, "x").ok());
  fs::create_directory(out2 + "/run1");
  WriteAll(out2 + "/run1/trajectory.txt", "precious");
  st = WriteOutput(out2, "y");
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("1 entries sdslam did not write there (run1/)"), std::string::npos)
      << st.message();
  EXPECT_EQ(ReadAll(out2 + "/run1/trajectory.txt"), "precious");
  EXPECT_EQ(ReadAll(out2 + "/data.txt"), "x");
}

TEST(StagedOutputDir, AnOutputWithFewerFilesReplacesOneWithMore) {
  TempDir dir;
  const std::string out = dir / "out";
  {
    StagedOutputDir s;
    ASSERT_TRUE(s.Begin(out, kKind).ok());
    WriteAll(s.staging_dir() + "/out.yaml", "# sdslam test\n");
    WriteAll(s.staging_dir() + "/optional.bin", "x");
    ASSERT_TRUE(s.Commit().ok());
  }
  ASSERT_TRUE(WriteOutput(out, "x").ok());  // the manifest says optional.bin was ours
  EXPECT_FALSE(fs::exists(out + "/optional.bin"));
}

}  // namespace
}  // namespace sdslam
